# ASan + UBSan for every target when BDEM_SANITIZE is on. Applied globally so that the test
# executables and the libraries they link agree on the instrumented runtime.
if(BDEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
