# Catch2 tests, one file per module under the same sub-path as the source.
include(Catch)

add_executable(gbm_tests
  main.cpp
  engine/core/test_parallel.cpp
  engine/core/test_bound.cpp
  engine/geometry/test_laguerre.cpp
  engine/geometry/test_polyhedron.cpp
  engine/geometry/test_tessellation.cpp
  engine/geometry/test_morphology.cpp
  engine/geometry/test_regularise.cpp
  engine/geometry/test_zoning.cpp
  engine/geometry/test_estimate.cpp
  engine/geometry/test_specimen.cpp
  engine/model/test_model.cpp
  engine/partition/test_partition.cpp
  engine/solver/test_solver.cpp
  engine/solver/test_distributed.cpp
  engine/solver/test_local_relaxation.cpp
  engine/solver/test_contact_search.cpp
  engine/solver/test_tbb_executor.cpp
  engine/solver/test_corrosion.cpp
  engine/monitor/test_gauges.cpp
  engine/monitor/test_cracks.cpp
  engine/monitor/test_derived.cpp
  engine/monitor/test_localisation.cpp
  engine/protocols/test_protocol.cpp
  engine/protocols/test_runner.cpp
  engine/protocols/test_ucs.cpp
  engine/protocols/test_confinement.cpp
  engine/protocols/test_extremes.cpp
  engine/protocols/test_brazilian.cpp
  engine/protocols/test_creep.cpp
  engine/protocols/test_creep_calibration.cpp
  engine/protocols/test_calibration.cpp
  io/test_units.cpp
  io/test_scene.cpp
  io/test_geometry_writer.cpp
  io/test_neper_tess.cpp
  io/test_results.cpp
  io/test_checkpoint.cpp
  io/test_json.cpp
  io/test_scene_edit.cpp
  io/test_scene_fuzz.cpp
  apps/test_tessellate_command.cpp
  apps/test_run_command.cpp
  apps/test_run_fuzz.cpp
  apps/test_calibrate_command.cpp
  apps/test_study_command.cpp
  apps/test_suite_command.cpp
  apps/test_main.cpp
  apps/test_run_progress.cpp
  apps/test_jobs.cpp
  apps/test_slurm.cpp
  apps/test_ranks.cpp
  ${PROJECT_SOURCE_DIR}/apps/jobs.cpp
  ${PROJECT_SOURCE_DIR}/apps/slurm.cpp
  ${PROJECT_SOURCE_DIR}/apps/ranks.cpp
  kernels/test_tetrahedron.cpp
  kernels/test_zone_pass.cpp
  kernels/test_contact_pass.cpp
  kernels/test_point_pass.cpp
  kernels/test_contact_law.cpp
  kernels/test_corrosion.cpp
  kernels/test_grid_point.cpp
  kernels/test_proximity.cpp
  kernels/test_pressure.cpp
  engine/solver/test_pressure.cpp
  verification/test_elastic.cpp
  verification/test_contact.cpp
  verification/test_creep.cpp
  regression/test_small_scenes.cpp
)
target_link_libraries(gbm_tests PRIVATE gbm_io gbm_geometry gbm_model gbm_partition gbm_solver gbm_monitor
                      gbm_protocols gbm_kernels Catch2::Catch2 HDF5::HDF5 fmt::fmt TBB::tbb)
target_compile_definitions(gbm_tests PRIVATE
  GBM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  GBM_SCENES="${PROJECT_SOURCE_DIR}/apps/scenes"
  GBM_APPS="${PROJECT_SOURCE_DIR}/apps"
  GBM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GBM_CLI="$<TARGET_FILE:gbm>")
add_dependencies(gbm_tests gbm)
# --warn NoTests: a ctest entry whose name matches no test case fails instead of passing with
# nothing run (a ';' in a test's name splits it in CMake's list, so no name may hold one).
# The sanitizer preset lists only the fast cases (GBM_TEST_SPEC "~[slow]"), with a longer limit
# per case, so that CI runs them through ctest on both cores. [slow] marks a case that takes more
# than about 20 s in Release and whose code a faster case also runs: a large specimen, a ladder of
# scenes through `gbm suite --only`, a kill-and-resume of a kind another resume case covers.
# Sanitized, such a case runs 6-8 times longer (437 s for the intragranular suite), which CI's 90
# minutes cannot hold; the release stage runs every case.
set(GBM_TEST_SPEC "" CACHE STRING "Catch2 test spec of the cases ctest lists (empty: all)")
set(GBM_TEST_TIMEOUT 600 CACHE STRING "ctest's limit per test case (s)")
if(GBM_TEST_SPEC)
  catch_discover_tests(gbm_tests TEST_SPEC "${GBM_TEST_SPEC}" TEST_PREFIX "gbm:"
                       EXTRA_ARGS --warn NoTests PROPERTIES TIMEOUT ${GBM_TEST_TIMEOUT} LABELS catch)
else()
  catch_discover_tests(gbm_tests TEST_PREFIX "gbm:" EXTRA_ARGS --warn NoTests
                       PROPERTIES TIMEOUT ${GBM_TEST_TIMEOUT} LABELS catch)
endif()

# The pass counter's rules (perf/pass_counts.py): operations by lanes, callgrind's positions.
add_test(NAME "perf:pass_counts.py counts an instruction's operations by its lanes and reads callgrind's positions"
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/perf/test_pass_counts.py)
# The scaling model (perf/scaling_model.py, docs/scaling.md) on numbers worked by hand.
add_test(NAME "perf:scaling_model.py models a distributed cycle from its compute, halo and reductions"
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/perf/test_scaling_model.py)
# The plot script, on synthetic run folders (Debian's python3-matplotlib and python3-h5py).
add_test(NAME "gbm:plot_results.py draws every figure of UCS, Brazilian, creep and interrupted runs"
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/apps/test_plot_results.py)

# io's scene headers pull in plain spec headers only (tests/io/check_plain_headers.sh).
get_target_property(GBM_EIGEN_INCLUDE Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
add_test(NAME "io:scene.hpp includes plain spec headers only, not the solver or the protocols"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/io/check_plain_headers.sh ${CMAKE_CXX_COMPILER}
                 ${PROJECT_SOURCE_DIR} ${GBM_EIGEN_INCLUDE})

# One model across processes: mpirun -np 1, 2 and 3 gbm run writes the single process's run
# folder bit for bit, and a run killed on 2 ranks resumes on 1 and on 3 (docs/scaling.md).
# Skipped, and shown as skipped, without MPI (bash scripts/setup.sh --with-mpi).
add_test(NAME "gbm:mpi: mpirun at 1, 2 and 3 ranks writes the single process's run folder bit for bit, and resumes at another rank count"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/ranks.sh $<TARGET_FILE:gbm>
                 ${PROJECT_SOURCE_DIR}/apps/scenes)
set_tests_properties("gbm:mpi: mpirun at 1, 2 and 3 ranks writes the single process's run folder bit for bit, and resumes at another rank count"
                     PROPERTIES LABELS mpi SKIP_RETURN_CODE 77 TIMEOUT 1200 RUN_SERIAL TRUE)

# gbm's job arrays on a real Slurm: a one-node cluster on this machine (scripts/slurm-local.sh,
# docs/slurm.md). Skipped, and shown as skipped, where the cluster cannot start (no slurm-wlm or
# munge: bash scripts/setup.sh --with-slurm; not root).
add_test(NAME "gbm:slurm: the quick suite's ladder and a study run as job arrays on a local Slurm and gather the local tables"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/slurm_cluster.sh $<TARGET_FILE:gbm>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties("gbm:slurm: the quick suite's ladder and a study run as job arrays on a local Slurm and gather the local tables"
                     PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 1800 RUN_SERIAL TRUE)
# One model across ranks launched by Slurm: srun --mpi=pmix, and srun and mpirun inside a batch
# job, on the local cluster, write the single process's run folder. Skipped, and shown as
# skipped, without MPI or Slurm.
add_test(NAME "gbm:slurm: srun and a batch job's srun and mpirun spread one run over 2 ranks and write the single process's run folder bit for bit"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/slurm_ranks.sh $<TARGET_FILE:gbm>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties("gbm:slurm: srun and a batch job's srun and mpirun spread one run over 2 ranks and write the single process's run folder bit for bit"
                     PROPERTIES LABELS "slurm;mpi" SKIP_RETURN_CODE 77 TIMEOUT 1200 RUN_SERIAL TRUE)
