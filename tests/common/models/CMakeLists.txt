fedec_add_test(NAME models_test
  SOURCES
    golden_weights.cc
    presets_test.cc
    golden_test.cc
  DEPS fedec::models)
target_compile_options(models_test PRIVATE -Wno-maybe-uninitialized)
