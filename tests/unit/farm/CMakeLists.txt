# shfarm: its planning arithmetic (unit test), and the tool against a real
# single-node Slurm started and stopped by the test itself (scripts/slurm-local).
shl_add_unit_test(farm SOURCES farmplan_test.cpp DEPS shl_farmplan)
add_test(NAME farm_slurm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm_slurm_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(farm_slurm PROPERTIES LABELS slurm TIMEOUT 300)
# shpass pipelines as chained arrays, and a node lost while a task runs.
add_test(NAME farm_chain_slurm
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm_chain_slurm_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(farm_chain_slurm PROPERTIES LABELS slurm TIMEOUT 300)
