#!/bin/sh
# meson install into a temporary directory (DESTDIR), then what was installed used the way a
# user would:
#   1. every piece is where the configured paths say: the plugin, the metadata library, its
#      headers and gstreamer-mocap-1.0.pc, and the data directory (models/ as it is);
#   2. gst-inspect-1.0, pointed only at the installed plugin, finds mocap and its elements;
#   3. pkg-config, given the installed .pc, builds the C++ example (and the game) against the
#      installed header and library, and the example runs;
#   4. mocapsrc runs from the installed plugin on the installed data with MOCAP_DATA_DIR unset
#      and the source tree hidden (a private mount namespace puts an empty directory over the
#      source tree and the DESTDIR's data where the configured data directory is). Where
#      unshare(1) cannot make namespaces, MOCAP_DATA_DIR points at the installed data instead;
#   5. the Python example (PyGObject) runs the whole chain on the installed plugin and data
#      (the test tree, $MOCAP_TEST_TREE, for treefilter).
#   install.sh EXAMPLE_SOURCE
# The environment (tests/export/meson.build): MESON, MESON_BUILD_ROOT, MESON_SOURCE_ROOT,
# MOCAP_PREFIX, MOCAP_LIBDIR, MOCAP_PLUGINDIR, MOCAP_INSTALLED_DATADIR, MOCAP_INCLUDEDIR.
# KEEP_INSTALL=1 keeps the temporary directory, to look at.
set -eu
example_source=$1

fail() {
  echo "install: $*" >&2
  exit 1
}

dest=$(mktemp -d /tmp/gst-mocap-install-XXXXXX)
trap 'rm -rf "$dest"' EXIT
"$MESON" install -C "$MESON_BUILD_ROOT" --no-rebuild --quiet --destdir "$dest" ||
  fail "meson install failed"

plugindir=$dest$MOCAP_PLUGINDIR
libdir=$dest$MOCAP_LIBDIR
includedir=$dest$MOCAP_INCLUDEDIR/gstreamer-1.0
datadir=$dest$MOCAP_INSTALLED_DATADIR

# 1. The files.
for f in "$plugindir/libgstmocap.so" \
         "$libdir/libgstmocapmeta-1.0.so" "$libdir/libgstmocapmeta-1.0.so.0" \
         "$libdir/pkgconfig/gstreamer-mocap-1.0.pc" \
         "$includedir/gst/mocap/mocapmeta.h" "$includedir/gst/mocap/mocap-skeleton.h" \
         "$datadir/body/sizes.tsv" "$datadir/motions/cmu/13_29.bvh" \
         "$datadir/motions/cmu/LICENSE-CMU-TERMS.txt" "$datadir/scenes/vtest/background.png"; do
  [ -e "$f" ] || fail "not installed: ${f#"$dest"}"
done
diff -rq "$MESON_SOURCE_ROOT/models" "$datadir" ||
  fail "the installed data directory is not models/"
echo "install: files in place under $MOCAP_PREFIX (data in $MOCAP_INSTALLED_DATADIR)"

# Only what was installed: no build-tree plugin, a fresh registry, the installed library.
export GST_PLUGIN_PATH_1_0="$plugindir" GST_PLUGIN_PATH="$plugindir"
export GST_REGISTRY_1_0="$dest/registry.bin" GST_REGISTRY="$dest/registry.bin"
export LD_LIBRARY_PATH="$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
unset MOCAP_DATA_DIR

# 2. gst-inspect-1.0 finds the installed plugin.
gst-inspect-1.0 mocap > "$dest/inspect.txt" || fail "gst-inspect-1.0 does not find mocap"
grep -q "Filename *$plugindir/libgstmocap.so" "$dest/inspect.txt" ||
  fail "gst-inspect-1.0 found another mocap plugin: $(grep Filename "$dest/inspect.txt")"
for element in bgsubtract silpyramid mocapsrc posefilesink; do
  gst-inspect-1.0 "$element" > /dev/null || fail "gst-inspect-1.0 does not find $element"
done
echo "install: gst-inspect-1.0 finds mocap in ${plugindir#"$dest"}"

# 3. pkg-config with the installed .pc builds the example. DESTDIR moved the files, so a copy
# of the .pc says where the prefix is now; everything else in it stays as installed.
mkdir "$dest/pkgconfig"
sed "s|^prefix=.*|prefix=$dest$MOCAP_PREFIX|" "$libdir/pkgconfig/gstreamer-mocap-1.0.pc" \
  > "$dest/pkgconfig/gstreamer-mocap-1.0.pc"
flags=$(PKG_CONFIG_PATH="$dest/pkgconfig" pkg-config --cflags --libs gstreamer-mocap-1.0 \
  gstreamer-app-1.0) || fail "pkg-config does not take gstreamer-mocap-1.0.pc"
case "$flags" in
  *"-I$includedir"*) ;;
  *) fail "pkg-config does not point at the installed headers: $flags" ;;
esac
# shellcheck disable=SC2086
${CXX:-c++} -std=c++17 -Wall -Werror "$example_source" -o "$dest/mocap-print-poses" $flags ||
  fail "the example does not build against the installed header"
echo "install: the example builds with pkg-config gstreamer-mocap-1.0"
# ... and so does the game, with OpenCV for its drawing.
game_flags=$(PKG_CONFIG_PATH="$dest/pkgconfig" pkg-config --cflags --libs gstreamer-mocap-1.0 \
  opencv4) || fail "pkg-config does not take gstreamer-mocap-1.0.pc with opencv4"
game="$MESON_SOURCE_ROOT/examples/game"
# shellcheck disable=SC2086
${CXX:-c++} -std=c++17 -Wall -Werror "$game/mocap-game.cpp" "$game/game.cc" "$game/stage.cc" \
  -o "$dest/mocap-game" $game_flags || fail "the game does not build against the installed header"
echo "install: the game builds with pkg-config gstreamer-mocap-1.0 opencv4"

# 4. mocapsrc from the installed plugin and data, the source tree out of sight.
play="mocapsrc num-buffers=2 ! video/x-raw,width=160,height=120 ! appsink name=sink"
data_parent=$(dirname "$MOCAP_INSTALLED_DATADIR")
# shellcheck disable=SC2016
if [ -d "$data_parent" ] &&
   unshare -rm sh -c 'mount -t tmpfs tmpfs "$1"' sh "$dest" 2>/dev/null; then
  # Nothing at the configured data directory either: mocapsrc must fail, which shows that the
  # source tree really is out of sight.
  # shellcheck disable=SC2016,SC2086
  if unshare -rm sh -c 'mount -t tmpfs tmpfs "$1" && mount -t tmpfs tmpfs "$2" && shift 2 &&
      "$@"' sh "$MESON_SOURCE_ROOT" "$data_parent" "$dest/mocap-print-poses" $play \
      > "$dest/hidden.txt" 2>&1; then
    fail "mocapsrc found data with the source tree hidden and nothing installed"
  fi
  # shellcheck disable=SC2016,SC2086
  unshare -rm sh -c 'mount -t tmpfs tmpfs "$1" && mount --bind "$2" "$3" && shift 3 && "$@"' \
    sh "$MESON_SOURCE_ROOT" "$dest$data_parent" "$data_parent" \
    "$dest/mocap-print-poses" $play > "$dest/play.txt" 2>&1 ||
    fail "mocapsrc does not run from the install: $(cat "$dest/play.txt")"
  how="MOCAP_DATA_DIR unset, the source tree hidden"
else
  # shellcheck disable=SC2086
  MOCAP_DATA_DIR="$datadir" "$dest/mocap-print-poses" $play > "$dest/play.txt" 2>&1 ||
    fail "mocapsrc does not run from the install: $(cat "$dest/play.txt")"
  how="MOCAP_DATA_DIR at the installed data (no mount namespace to hide the source tree)"
fi
grep -q '^2 frames, 2 with a pose$' "$dest/play.txt" || fail "$(cat "$dest/play.txt")"
echo "install: mocapsrc plays 13_29 from the installed plugin and data ($how)"

# 5. The Python example on the installed plugin and data.
. "$(dirname "$0")/gi-python.sh"
MOCAP_DATA_DIR="$datadir" "$python" "$MESON_SOURCE_ROOT/examples/python/print-poses.py" \
  --tree "$MOCAP_TEST_TREE" --frames 45 > "$dest/python.txt" 2>&1 ||
  fail "the Python example does not run from the install: $(cat "$dest/python.txt")"
grep -q '^end of stream: 45 frames, [1-9][0-9]* with a pose' "$dest/python.txt" ||
  fail "the Python example saw no pose: $(tail -3 "$dest/python.txt")"
echo "install: the Python example tracks from the installed plugin and data"
[ -z "${KEEP_INSTALL:-}" ] || { trap - EXIT; echo "install: kept in $dest"; }
