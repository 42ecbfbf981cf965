fedec_add_test(NAME models_test
  SOURCES
    golden_weights.cc
    memory_source.cc
    presets_test.cc
    golden_test.cc
    batch_builder_test.cc
    trainer_test.cc
  DEPS fedec::models)
target_compile_options(models_test PRIVATE -Wno-maybe-uninitialized)
