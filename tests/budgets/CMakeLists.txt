# The budgets kept by tests: file and function lengths and private includes (a script), and
# every public header compiling alone: one translation unit per header, built file by file (a
# unity build would hide a missing include), in the test build (-DGRANMOD_WERROR=ON, what the
# quick start's `test` and CI build) without the sanitizers, so a plain build is not slowed.
add_test(NAME budgets/files_and_includes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_budgets.sh ${PROJECT_SOURCE_DIR})
# The floors: each room includes only those below it, tools/ and python/ do not know each other,
# no two files of a room include each other.
add_test(NAME budgets/floors COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_floors.py ${PROJECT_SOURCE_DIR})
if(GRANMOD_WERROR AND NOT GRANMOD_SANITIZE)
  set(alone_sources)
  foreach(room base theory stats dem_verify interop io workflows)
    file(GLOB_RECURSE headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/${room}/include
         ${PROJECT_SOURCE_DIR}/${room}/include/granmod/*.hpp)
    foreach(header ${headers})
      string(MAKE_C_IDENTIFIER ${header} stem)
      set(source ${CMAKE_CURRENT_BINARY_DIR}/alone/${stem}.cpp)
      file(CONFIGURE OUTPUT ${source} CONTENT "#include \"${header}\"\n")
      list(APPEND alone_sources ${source})
    endforeach()
  endforeach()
  add_library(public_headers_alone OBJECT ${alone_sources})
  target_link_libraries(public_headers_alone PRIVATE granmod::workflows granmod::dem granmod::interop granmod::io granmod::base)
  set_target_properties(public_headers_alone PROPERTIES UNITY_BUILD OFF)
  granmod_warnings(public_headers_alone)
  granmod_front_end(public_headers_alone)
endif()
