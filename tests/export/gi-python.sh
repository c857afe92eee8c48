# Sourced by the tests that run the Python example: sets `python` to a python3 that has PyGObject
# and GStreamer's introspection data, or exits 1 saying what to install. Debian's python3-gi is
# for Debian's python3; a python3 earlier in PATH (pyenv, a virtualenv) may not have it.
python=""
for candidate in python3 /usr/bin/python3; do
  if "$candidate" -c 'import gi; gi.require_version("Gst", "1.0")' 2>/dev/null; then
    python=$candidate
    break
  fi
done
if [ -z "$python" ]; then
  echo "no python3 with PyGObject and GStreamer's introspection data:" \
    "install python3-gi gir1.2-gstreamer-1.0 (./scripts/install-deps.sh does)" >&2
  exit 1
fi
