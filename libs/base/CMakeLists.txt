add_library(bdem_base
  src/Checksum.cpp
  src/Communicator.cpp
  src/Error.cpp
  src/Log.cpp
  src/Progress.cpp
)
add_library(bdem::base ALIAS bdem_base)
target_include_directories(bdem_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(bdem_base PUBLIC cxx_std_20)
bdem_set_warnings(bdem_base)
