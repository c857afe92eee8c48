# Applications that read what the elements produce, through the public metadata library only
# (docs/applications.md). Built with the project and run by tests/export; each also builds on its
# own against an installed gst-mocap with pkg-config (see the file's header).
subdir('cpp')
subdir('game')
