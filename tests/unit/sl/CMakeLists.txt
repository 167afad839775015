shl_add_unit_test(sl SOURCES parser_test.cpp vm_test.cpp compiler_test.cpp builtins_test.cpp DEPS shl_sl)
