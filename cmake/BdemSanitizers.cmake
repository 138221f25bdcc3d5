# ASan + UBSan for every target when BDEM_SANITIZE is on. Applied globally so that the test
# executables and the libraries they link agree on the instrumented runtime.
if(BDEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # Without use-after-scope checks. They poison and unpoison every Eigen temporary whose address is
  # taken, and GCC does not inline Eigen's small functions under ASan, so the engine's kernels stepped
  # 14 times slower than in Release; without them 4.6 times (runCyclic at the test preset cut to one
  # cycle at 500 Hz, 1 thread: 50.0 s with them, 16.6 s without, 3.6 s in Release). Heap overflows, use
  # after free, stack and global buffer overflows and leaks are still caught: the faults this project
  # has had were all on the heap.
  add_compile_options(-fno-sanitize-address-use-after-scope)
  # The sanitizers change GCC's inlining, and it then takes the boost::optional in CGAL's ray cast for
  # uninitialized (a false positive inside a system header); the Release build keeps the warning.
  add_compile_options(-Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()
