add_library(bdem_core
  src/Material.cpp
  src/MassProperties.cpp
  src/Simulation.cpp
  src/Neighbours.cpp
  src/Step.cpp
  src/Distributed.cpp
  src/TimeStep.cpp
  src/Spectrum.cpp
  src/EnergyLedger.cpp
  src/Equilibrium.cpp
  src/Guards.cpp
  src/SimulationState.cpp
  src/Mirror.cpp
  src/SpatialOrder.cpp
)
add_library(bdem::core ALIAS bdem_core)
target_include_directories(bdem_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(bdem_core PUBLIC bdem::base Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
bdem_set_warnings(bdem_core)
bdem_precompile(bdem_core)
# sqrt without errno lets the compiler inline it; results are unchanged (IEEE sqrt).
target_compile_options(bdem_core PRIVATE -fno-math-errno)
# The vector pair law (src/LawLanes.h) passes AVX packs only between inlined helpers, so the warning
# that their calling convention differs with and without AVX does not apply.
set_source_files_properties(src/Step.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
# The step loop is the hot path: let the compiler use the host's vector units only when asked, so that
# binaries stay portable by default.
option(BDEM_NATIVE "Compile the engine for the build machine's CPU (-march=native)" OFF)
if(BDEM_NATIVE)
  target_compile_options(bdem_core PRIVATE -march=native)
endif()
