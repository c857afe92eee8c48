#!/bin/sh
# An independent reader accepts posefilesink's BVH: three.js's BVHLoader, under Node.js.
#   threejs.sh DIR   (DIR: package.json, package-lock.json and check-bvh.mjs)
# Installs three, at the version package-lock.json pins, into $NPM_PREFIX (in the build
# directory) the first time; then writes a clip with gst-launch-1.0 (BVH and NDJSON of the same
# buffers) and has check-bvh.mjs load the BVH and pose the skeleton where the NDJSON says the
# joints are; then kills a pipeline while it writes and loads what it left.
# Skipped (exit 77) only when node or npm is not installed.
set -eu
here=$1
prefix=$NPM_PREFIX
for tool in node npm; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "SKIP: $tool is not installed; this test runs three.js's BVHLoader under Node.js"
    exit 77
  fi
done

mkdir -p "$prefix"
if ! cmp -s "$here/package-lock.json" "$prefix/package-lock.json" ||
   [ ! -f "$prefix/node_modules/three/package.json" ]; then
  cp "$here/package.json" "$here/package-lock.json" "$prefix/"
  npm ci --prefix "$prefix" --no-audit --no-fund --loglevel=error
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
clip="mocapsrc motion=$MOCAP_DATA_DIR/motions/cmu/13_32.bvh"
caps="video/x-raw,width=160,height=120,framerate=30/1"

# shellcheck disable=SC2086
"$GST_LAUNCH" -q $clip ! $caps ! tee name=t \
  ! queue ! posefilesink pose=truth location="$work/jump.ndjson" \
  t. ! queue ! posefilesink pose=truth format=bvh location="$work/jump.bvh"
node "$here/check-bvh.mjs" "$prefix" "$work/jump.bvh" "$work/jump.ndjson"

# shellcheck disable=SC2086
"$GST_LAUNCH" -q $clip loop=true ! $caps \
  ! posefilesink pose=truth format=bvh unit=cm location="$work/killed.bvh" &
pid=$!
i=0
while [ "$i" -lt 200 ] && [ "$(wc -c < "$work/killed.bvh" 2>/dev/null || echo 0)" -lt 30000 ]; do
  sleep 0.1
  i=$((i + 1))
done
kill -9 "$pid"
wait "$pid" 2>/dev/null || true
node "$here/check-bvh.mjs" "$prefix" "$work/killed.bvh"
