# Point-based occlusion and colour bleeding: closed forms, a brute-force ray cast, cloud files.
shl_add_unit_test(pointbased SOURCES pointbased_test.cpp DEPS shl_pointbased)
shl_add_unit_test(pointbased_grid SOURCES gridshading_test.cpp DEPS shl_pointbased)
