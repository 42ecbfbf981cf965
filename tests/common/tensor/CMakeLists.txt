fedec_add_test(NAME tensor_test SOURCES model_state_test.cc DEPS fedec::tensor)
