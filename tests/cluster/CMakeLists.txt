# The cluster path on a real SLURM: a single-node cluster on this machine runs the tiny
# protocol as a job array plus the dependent merge, compared byte for byte with an unsharded
# run, and an array with a failing task whose merge must be cancelled (about a minute on 2
# cores). Registered when SLURM and munge are installed
# (scripts/install-deps --cluster, then configure again); `make test-cluster` installs them and
# runs it in any case. It needs root for the daemons and reports itself skipped otherwise.
find_program(APPARATUS_SLURMCTLD slurmctld PATHS /usr/sbin)
find_program(APPARATUS_MUNGED munged PATHS /usr/sbin)
find_program(APPARATUS_SBATCH sbatch)
if(NOT APPARATUS_SLURMCTLD OR NOT APPARATUS_MUNGED OR NOT APPARATUS_SBATCH)
  message(STATUS "apparatus: SLURM test not registered (scripts/install-deps --cluster, or make test-cluster)")
  return()
endif()
set(cluster_environment APPARATUS_CACHE_DIR=off)
if(APPARATUS_TSAN_OPTIONS)
  list(APPEND cluster_environment "${APPARATUS_TSAN_OPTIONS}")
endif()
add_test(NAME cluster.slurm
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/slurm-test" $<TARGET_FILE:apparatus>)
set_tests_properties(cluster.slurm PROPERTIES LABELS "cluster" TIMEOUT 600 SKIP_RETURN_CODE 77
                                              PROCESSORS 2 ENVIRONMENT "${cluster_environment}")
