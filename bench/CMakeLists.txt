# Benchmark tools. The CGAL peer is built only when libcgal-dev is installed.
add_executable(meshrig_bench meshrig_bench.cpp)
target_link_libraries(meshrig_bench PRIVATE meshrig_core nlohmann_json::nlohmann_json)
target_compile_definitions(meshrig_bench PRIVATE MESHRIG_SHARED_DIR="${MESHRIG_SHARED_DIR}")

find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(cgal_skeleton cgal_skeleton.cpp)
  # The MCF skeleton needs an Eigen sparse solver (CGAL::Eigen_solver_traits).
  target_compile_definitions(cgal_skeleton PRIVATE CGAL_EIGEN3_ENABLED)
  target_link_libraries(cgal_skeleton PRIVATE CGAL::CGAL Eigen3::Eigen)
  message(STATUS "meshrig bench: CGAL ${CGAL_VERSION} found, building cgal_skeleton")
else()
  message(STATUS "meshrig bench: CGAL not found (install libcgal-dev), no cgal_skeleton")
endif()

add_executable(skin_bench skin_bench.cpp)
target_link_libraries(skin_bench PRIVATE meshrig_core)

# Intake speed on a ~1.1M-vertex mesh in every format.
add_executable(intake_bench intake_bench.cpp)
target_link_libraries(intake_bench PRIVATE meshrig_core)
target_compile_definitions(intake_bench PRIVATE MESHRIG_SHARED_DIR="${MESHRIG_SHARED_DIR}")
add_executable(skeleton_bench skeleton_bench.cpp)
target_link_libraries(skeleton_bench PRIVATE meshrig_core)
# Decimation alone (CPU time and an output hash, for levers that must keep the proxy).
add_executable(decimate_bench decimate_bench.cpp)
target_link_libraries(decimate_bench PRIVATE meshrig_core)
# Isotropic remeshing alone: time and the result's quality.
add_executable(remesh_bench remesh_bench.cpp)
target_link_libraries(remesh_bench PRIVATE meshrig_core)
# Skeleton stability: distance moved under tiny input jitter and one Loop subdivision.
add_executable(stability_bench stability_bench.cpp)
target_link_libraries(stability_bench PRIVATE meshrig_core)
target_compile_definitions(stability_bench PRIVATE MESHRIG_SHARED_DIR="${MESHRIG_SHARED_DIR}")
# Issue 3's quality rules per mesh (tree, joint count, inside, named extremities, size,
# resolution, determinism), in either extraction mode.
add_executable(quality_bench quality_bench.cpp)
target_link_libraries(quality_bench PRIVATE meshrig_core)
target_compile_definitions(quality_bench PRIVATE MESHRIG_SHARED_DIR="${MESHRIG_SHARED_DIR}")
