# Runs one libFuzzer target for a bounded amount of work: copies the seed
# corpus to a scratch directory (so the source tree is never written) and
# fuzzes from it.
#
# The gate must give the same verdict on every machine, so by default the
# mutation sequence is fixed (-seed) and bounded by a run count rather than by
# wall time alone; SECONDS only caps a slow machine.  Exploratory fuzzing with
# a fresh random seed and a longer budget: `make fuzz` (SHL_FUZZ_SEED=0).
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
if(SEED AND EXISTS ${SEED})
  file(GLOB seeds ${SEED}/*)
  if(seeds)
    file(COPY ${seeds} DESTINATION ${WORK})
  endif()
endif()
set(fuzz_seed 1)
if(DEFINED ENV{SHL_FUZZ_SEED})
  set(fuzz_seed $ENV{SHL_FUZZ_SEED})
endif()
set(fuzz_runs ${RUNS})
if(DEFINED ENV{SHL_FUZZ_RUNS})
  set(fuzz_runs $ENV{SHL_FUZZ_RUNS})
endif()
set(fuzz_seconds ${SECONDS})
if(DEFINED ENV{SHL_FUZZ_SECONDS})
  set(fuzz_seconds $ENV{SHL_FUZZ_SECONDS})
endif()
execute_process(COMMAND ${EXE} -seed=${fuzz_seed} -runs=${fuzz_runs}
                        -max_total_time=${fuzz_seconds} -rss_limit_mb=2048
                        -timeout=10 -print_final_stats=1 -artifact_prefix=${WORK}/
                        ${WORK}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzzer ${EXE} failed with ${rc} (seed ${fuzz_seed}); "
                      "the crashing input is in ${WORK}/crash-* or ${WORK}/timeout-*")
endif()
