shl_add_unit_test(sl SOURCES parser_test.cpp vm_test.cpp DEPS shl_sl)
