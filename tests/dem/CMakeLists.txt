find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # the rigidity test's dense reference
add_executable(test_dem test_names.cpp test_contact_dynamics.cpp test_contact_force.cpp test_packing.cpp test_probe.cpp test_ladder.cpp test_linear_response.cpp test_block_cg.cpp test_block_lanczos.cpp test_rigidity.cpp test_modes.cpp test_tangential_turning.cpp test_scenes.cpp
                        test_spin_barrier.cpp test_stress_control.cpp test_checkpoint.cpp)
target_link_libraries(test_dem PRIVATE granmod::dem Eigen3::Eigen Catch2::Catch2WithMain)
# The spin barrier is the engine's own (src/spin_barrier.hpp), tested here all the same.
target_include_directories(test_dem PRIVATE ${PROJECT_SOURCE_DIR}/dem_verify/src)
granmod_warnings(test_dem)
granmod_front_end(test_dem)
catch_discover_tests(test_dem TEST_PREFIX "dem/")
