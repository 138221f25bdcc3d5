# bdem_set_warnings(target): the project's warning set, errors when BDEM_WERROR is on (CI).
function(bdem_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wno-sign-conversion -Wnon-virtual-dtor -Woverloaded-virtual)
  if(BDEM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
