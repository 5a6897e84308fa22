# The libFuzzer targets (docs/robustness.md): configure a build of their own with clang,
#   cmake -S . -B build-fuzz -DSCREE_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
# and run them with fuzz/run.sh.
set(SCREE_FUZZ_TARGETS stl checkpoint options runfile)
foreach(t ${SCREE_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE scree_lua)
  target_compile_options(fuzz_${t} PRIVATE ${SCREE_WARN})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
list(TRANSFORM SCREE_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE SCREE_FUZZ_EXES)
add_custom_target(fuzz_all DEPENDS ${SCREE_FUZZ_EXES})

# writes fuzz/corpus/<target>/ (a plain program: no libFuzzer main)
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE scree_lua)
target_compile_options(fuzz_make_seeds PRIVATE ${SCREE_WARN})
