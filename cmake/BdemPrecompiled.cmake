# bdem_precompile(target [GTEST]): precompile the heavy third-party headers that most of a target's
# sources include. Parsing Eigen costs about 3 s and GoogleTest about 2 s per source file on the 2-core
# CI machine, more than the sources themselves for most tests; a target with few sources is left alone
# (building the header costs as much as it saves). BDEM_PRECOMPILE=OFF turns it off.
option(BDEM_PRECOMPILE "Precompile Eigen (and GoogleTest for the tests) per target" ON)
function(bdem_precompile target)
  cmake_parse_arguments(ARG "GTEST" "" "" ${ARGN})
  if(NOT BDEM_PRECOMPILE)
    return()
  endif()
  target_precompile_headers(${target} PRIVATE <Eigen/Core> <Eigen/Geometry>)
  if(ARG_GTEST)
    target_precompile_headers(${target} PRIVATE <gtest/gtest.h>)
  endif()
endfunction()
