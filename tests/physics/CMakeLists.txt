bdem_add_gtest(physicsEngine LABEL physics
  SOURCES SingleBodyTest.cpp CollisionTest.cpp DampingTest.cpp FrictionTest.cpp ShearRotationTest.cpp
          BondTest.cpp ClumpTest.cpp ConservationTest.cpp DeterminismTest.cpp StabilityTest.cpp WallTest.cpp
          StateTest.cpp ClusterBedTest.cpp ClumpLoadTest.cpp PeriodicTest.cpp SpectralStepTest.cpp MirrorTest.cpp
          VectorKernelTest.cpp SpatialOrderTest.cpp HeldAtRestTest.cpp
  LIBS bdem::core bdem::ballast)
