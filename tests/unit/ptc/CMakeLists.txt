shl_add_unit_test(ptc
  SOURCES ptcfile_test.cpp pointcloud_test.cpp capi_c.c ptclookup_test.cpp
  DEPS shl_ptc ZLIB::ZLIB)
