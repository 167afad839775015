shl_add_unit_test(ri SOURCES ri_test.cpp capi_test.cpp input_test.cpp compat_test.cpp DEPS shl_ri)
