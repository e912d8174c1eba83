# granmod_warnings(target): the project's warning set, as errors when GRANMOD_WERROR is on.
function(granmod_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  if(GRANMOD_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
