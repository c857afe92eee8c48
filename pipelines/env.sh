# Sourced by the pipeline scripts, or by you from the top of the source tree
# (`. pipelines/env.sh`): use the plugin from the build tree when there is one (and an installed
# plugin otherwise), and the data in models/.
if [ -n "${BASH_SOURCE:-}" ]; then
  top="$(cd "$(dirname "${BASH_SOURCE}")/.." && pwd)"       # bash, sourced or run
elif [ -f "$(dirname "$0")/env.sh" ] && [ -d "$(dirname "$0")/../gst-plugin" ]; then
  top="$(cd "$(dirname "$0")/.." && pwd)"                   # sourced by a pipeline script
else
  top="$(pwd)"                                              # sourced by hand from the top
fi
if [ -f "$top/build/gst-plugin/libgstmocap.so" ]; then
  export GST_PLUGIN_PATH="$top/build/gst-plugin${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
  export MOCAP_DATA_DIR="${MOCAP_DATA_DIR:-$top/models}"
fi
if ! gst-inspect-1.0 bgsubtract >/dev/null 2>&1; then
  echo "The mocap plugin is not found: build it with ./scripts/build.sh (or meson install it)." >&2
  # sourced by hand: do not close the shell
  return 1 2>/dev/null || exit 1
fi
