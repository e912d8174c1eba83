add_executable(test_dem test_contact_dynamics.cpp test_contact_force.cpp test_packing.cpp test_probe.cpp test_ladder.cpp test_linear_response.cpp
                        test_spin_barrier.cpp test_stress_control.cpp test_checkpoint.cpp)
target_link_libraries(test_dem PRIVATE granmod::dem Catch2::Catch2WithMain)
granmod_warnings(test_dem)
# Its files each name the paper's sphere radius and their scene helpers at file scope.
set_target_properties(test_dem PROPERTIES UNITY_BUILD OFF)
catch_discover_tests(test_dem TEST_PREFIX "dem/")
