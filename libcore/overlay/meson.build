# What poseoverlay draws: the projection fitted to a pose's own 3D→2D joints, the body model
# posed from camera-frame rotations, the mesh, skeleton and silhouette layers, the status text.
libcore_sources += files('projection_fit.cc', 'pose_overlay.cc')
libcore_tests += ['overlay/projection_fit_test.cc', 'overlay/pose_overlay_test.cc']
