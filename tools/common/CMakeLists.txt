# Shared by all tools: argument parsing, --threads, error reporting.
add_library(shl_toolcommon STATIC toolmain.cpp)
target_include_directories(shl_toolcommon PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shl_toolcommon PUBLIC shl_util CLI11::CLI11)
target_compile_options(shl_toolcommon PRIVATE ${SHL_WARNINGS})
# --version of every tool prints the project's version.
target_compile_definitions(shl_toolcommon PRIVATE SHL_VERSION="${PROJECT_VERSION}")
