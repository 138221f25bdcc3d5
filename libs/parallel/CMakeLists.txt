# MPI for the tools: optional. Without MPI every tool builds and runs as before, and -parallel says why
# it cannot.
add_library(bdem_parallel src/MpiSession.cpp)
add_library(bdem::parallel ALIAS bdem_parallel)
target_include_directories(bdem_parallel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bdem_parallel PUBLIC bdem::base PRIVATE MPI::MPI_CXX)
bdem_set_warnings(bdem_parallel)
