libcore_sources += files('background_model.cc', 'silhouette_mask.cc')
libcore_tests += ['background/background_model_test.cc', 'background/silhouette_mask_test.cc']
