libcore_sources += files('data_path.cc')
