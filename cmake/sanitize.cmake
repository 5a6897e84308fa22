# Instrumented builds, each in a build folder of its own (docs/robustness.md):
#   -DSCREE_SANITIZE=ON  everything (engine, binary, tests) with AddressSanitizer and
#                        UndefinedBehaviorSanitizer; any report ends the process with an error
#   -DSCREE_FUZZ=ON      the libFuzzer targets of fuzz/ (clang only), the same sanitizers on
#                        everything they link, plus libFuzzer's coverage instrumentation
if(SCREE_SANITIZE OR SCREE_FUZZ)
  set(SCREE_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  # GCC's null, nonnull-attribute and returns-nonnull-attribute checks make it stop folding
  # comparisons of addresses in constant expressions, which the contact model table's
  # static_asserts use; ASan still reports a null dereference (as a SEGV on address 0)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND SCREE_SANITIZER_FLAGS -fno-sanitize=null,nonnull-attribute,returns-nonnull-attribute)
  endif()
  add_compile_options(${SCREE_SANITIZER_FLAGS} -g1)
  add_link_options(${SCREE_SANITIZER_FLAGS})
endif()
if(SCREE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SCREE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # every library gets the coverage hooks; only the fuzz targets link libFuzzer's main
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
