# Sourced by the pipeline scripts: use the plugin from the build tree when there is one (and
# an installed plugin otherwise), and the data in models/.
top="$(cd "$(dirname "$0")/.." && pwd)"
if [ -f "$top/build/gst-plugin/libgstmocap.so" ]; then
  export GST_PLUGIN_PATH="$top/build/gst-plugin${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
  export MOCAP_DATA_DIR="${MOCAP_DATA_DIR:-$top/models}"
fi
if ! gst-inspect-1.0 bgsubtract >/dev/null 2>&1; then
  echo "The mocap plugin is not found: build it with ./scripts/build.sh (or meson install it)." >&2
  exit 1
fi
