add_test(NAME cli/predict COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_predict_cli.sh $<TARGET_FILE:granmod>)
add_test(NAME cli/fit_forces COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_fit_forces_cli.sh $<TARGET_FILE:granmod>)
add_test(NAME cli/pack_advance COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_pack_cli.sh $<TARGET_FILE:granmod>)
add_test(NAME cli/bad_inputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_inputs.sh $<TARGET_FILE:granmod>)
