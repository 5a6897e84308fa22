find_package(Catch2 2 REQUIRED)
file(GLOB SCREE_TEST_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(scree_tests main.cpp ${SCREE_TEST_SRC})
target_link_libraries(scree_tests PRIVATE scree_lua Catch2::Catch2)
target_compile_options(scree_tests PRIVATE ${SCREE_WARN})
target_compile_definitions(scree_tests PRIVATE
  SCREE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SCREE_BINARY="$<TARGET_FILE:scree>")

# one ctest entry per Catch2 tag, labelled the same, so `ctest -L physics` works
foreach(tag core physics io lua determinism scenario bodies geometry render bonds dragline rig)
  add_test(NAME ${tag} COMMAND scree_tests "[${tag}]" --order decl)
  set_tests_properties(${tag} PROPERTIES LABELS ${tag} ENVIRONMENT "OMP_NUM_THREADS=2"
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# the reference values in tests/data must match what tools/reference_values.py computes
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME reference_data COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/reference_values.py --check)
  set_tests_properties(reference_data PROPERTIES LABELS physics)
endif()

# every C++ source as the root .clang-format has it (tools/check_format.sh --fix reformats)
add_test(NAME format COMMAND ${PROJECT_SOURCE_DIR}/tools/check_format.sh)
set_tests_properties(format PROPERTIES LABELS core)
