shl_add_unit_test(ptc
  SOURCES ptcfile_test.cpp pointcloud_test.cpp capi_c.c ptclookup_test.cpp ptccamera_test.cpp
  DEPS shl_ptc ZLIB::ZLIB)

# Tool tests: a sample cloud (and shards of it) made by ptc_sample, then
# ptcinfo / ptcmerge / ptcview run on it with their outputs and exit codes checked.
add_executable(ptc_sample ptc_sample.cpp)
target_link_libraries(ptc_sample PRIVATE shl_ptc)
set(work ${CMAKE_CURRENT_BINARY_DIR}/tools)
file(MAKE_DIRECTORY ${work})
add_test(NAME ptc_tools_setup COMMAND ${CMAKE_COMMAND}
  -DSAMPLE=$<TARGET_FILE:ptc_sample> -DWORK=${work}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/make_samples.cmake)
set_tests_properties(ptc_tools_setup PROPERTIES FIXTURES_SETUP ptc_samples LABELS ptc)

# name, expected exit code, regex the output must match, command...
function(shl_ptc_tool_test name code regex)
  add_test(NAME ptc_tool_${name} COMMAND ${CMAKE_COMMAND}
    -DCODE=${code} -DREGEX=${regex} -DWORK=${work}
    "-DCMD=${ARGN}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_tool.cmake)
  set_tests_properties(ptc_tool_${name} PROPERTIES FIXTURES_REQUIRED ptc_samples LABELS ptc)
endfunction()

set(info $<TARGET_FILE:ptcinfo>)
set(merge $<TARGET_FILE:ptcmerge>)
set(view $<TARGET_FILE:ptcview>)
shl_ptc_tool_test(info_text 0 "points +4000.*coeff_15 +float +min"
  ${info} ${work}/sample.ptc)
shl_ptc_tool_test(info_json 0 "\"points\": 4000, .*\"name\": \"Cs\", \"type\": \"color\""
  ${info} --json ${work}/sample_v2.ptc)
shl_ptc_tool_test(info_gzip_dump 0 "version +1 \\(gzip\\).*point 1: P"
  ${info} --points 2 ${work}/sample_v1.ptc.gz)
shl_ptc_tool_test(info_truncated 1 "ptcinfo: .*truncated.ptc: byte [0-9]+: truncated point data: the header claims 4000 points but only 3999 are readable"
  ${info} ${work}/truncated.ptc)
shl_ptc_tool_test(info_missing 1 "ptcinfo: .*nothere.ptc: cannot open"
  ${info} ${work}/nothere.ptc)
shl_ptc_tool_test(info_usage 2 "file"
  ${info})
shl_ptc_tool_test(merge_shards 0 "wrote 4000 points from 3 files"
  ${merge} ${work}/shard0.ptc ${work}/shard1.ptc.gz ${work}/shard2.ptc -o ${work}/merged.ptc)
shl_ptc_tool_test(merge_equals_whole 0 ""
  ${CMAKE_COMMAND} -E compare_files ${work}/merged.ptc ${work}/sample.ptc)
set_tests_properties(ptc_tool_merge_equals_whole PROPERTIES DEPENDS ptc_tool_merge_shards)
shl_ptc_tool_test(merge_mismatch 1 "ptcmerge: .*other.ptc: variables \\(float occ\\) differ"
  ${merge} ${work}/sample.ptc ${work}/other.ptc -o ${work}/bad_merge.ptc)
shl_ptc_tool_test(view_scalar 0 "160 x 120"
  ${view} ${work}/sample.ptc -c occ -o ${work}/occ.png)
shl_ptc_tool_test(view_colour_exr 0 "64 x 48"
  ${view} ${work}/sample.ptc -c Cs --size 64x48 -o ${work}/cs.exr)
shl_ptc_tool_test(view_coeffs 0 "640 x 480 \\(4 x 4 grid\\)"
  ${view} ${work}/sample.ptc -c coeffs -o ${work}/coeffs.png)
shl_ptc_tool_test(view_given 0 "100 x 100"
  ${view} ${work}/sample_v1.ptc.gz -c dir --look-from 3,3,3 --look-at 0,0,0 --fov 30 --size 100x100 -o ${work}/dir.png)
shl_ptc_tool_test(view_shorthand 0 "32 x 32"
  ${view} ${work}/sample_v2.ptc -c Cs --view 0,4,0,0,0,0,50 --up 0,0,1 --size 32x32 -o ${work}/top.png)
shl_ptc_tool_test(view_damaged 1 "ptcview: .*truncated.ptc: byte [0-9]+: truncated point data"
  ${view} ${work}/truncated.ptc -c occ -o ${work}/never.png)
shl_ptc_tool_test(view_no_channel 2 "no channel 'nope' \\(channels: occ, Cs, dir, coeff_00"
  ${view} ${work}/sample.ptc -c nope -o ${work}/nope.png)
# Image size limits (8192 a side, 64 Mpixels with a coefficient grid): usage errors.
shl_ptc_tool_test(view_size_limit 2 "ptcview: --resolution: expected WxH \\(1..8192 each\\), got '16384x16384'"
  ${view} ${work}/sample.ptc -c occ --size 16384x16384 -o ${work}/huge.png)
shl_ptc_tool_test(view_grid_limit 2 "ptcview: --resolution: 4096x4096 in a 4 x 4 grid is more than 64 Mpixels"
  ${view} ${work}/sample.ptc -c coeffs --size 4096x4096 -o ${work}/huge.png)
