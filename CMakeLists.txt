cmake_minimum_required(VERSION 3.20)
project(scree VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "build type" FORCE)
endif()
option(SCREE_WERROR "treat warnings as errors" ON)
option(SCREE_NATIVE "tune for the building CPU (-march=native; OFF: a portable x86-64 build)" ON)
option(SCREE_SANITIZE "build everything with AddressSanitizer and UndefinedBehaviorSanitizer (a build folder of its own)" OFF)
option(SCREE_FUZZ "build the libFuzzer targets in fuzz/ (clang only; a build folder of its own)" OFF)
include(cmake/sanitize.cmake)

# gcc 12 reports false maybe-uninitialized warnings inside Eigen fixed-size expressions and false
# -Wrestrict ones inside std::string at -O3 (GCC PR 105329)
# (clang, which builds the fuzz targets, has neither warning)
set(SCREE_WARN -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND SCREE_WARN -Wno-maybe-uninitialized -Wno-restrict)
else()
  # clang: a saved struct's explicit padding bytes are never read by name
  set_source_files_properties(engine/dynamics/rigid_body.cpp PROPERTIES COMPILE_OPTIONS -Wno-unused-private-field)
endif()
if(SCREE_WERROR)
  list(APPEND SCREE_WARN -Werror)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(SCREE_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)

# the physics: knows nothing of Lua or GL
file(GLOB_RECURSE SCREE_ENGINE_SRC CONFIGURE_DEPENDS engine/*.cpp)
add_library(scree_engine STATIC ${SCREE_ENGINE_SRC})
target_include_directories(scree_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(scree_engine SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(scree_engine PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES})
target_compile_options(scree_engine PRIVATE ${SCREE_WARN})
target_compile_definitions(scree_engine PUBLIC SCREE_VERSION="${PROJECT_VERSION}")
# Eigen aligns fixed-size objects to 16 bytes whatever the instruction set: with AVX it would use
# 32, which inserts padding into the saved structs (uninitialised bytes in every checkpoint and
# state hash) and gives a native and a portable build different checkpoint layouts
target_compile_definitions(scree_engine PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=16)

# the renderer: scene -> OSMesa -> PNG, and plots through gnuplot; the engine never links GL
file(GLOB SCREE_RENDER_SRC CONFIGURE_DEPENDS render/*.cpp)
add_library(scree_render STATIC ${SCREE_RENDER_SRC})
# OSMesa is opened with dlopen at the first picture (render/draw.cpp): only its headers are used here
target_include_directories(scree_render PRIVATE $<TARGET_PROPERTY:PkgConfig::OSMESA,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(scree_render PUBLIC scree_engine PRIVATE PkgConfig::PNG ${CMAKE_DL_LIBS})
target_compile_options(scree_render PRIVATE ${SCREE_WARN})

# the Lua modules shipped inside the binary (require("scree.<name>")): lua/modules/<name>.lua
# turned into a generated C++ source at build time
file(GLOB SCREE_LUA_MODULES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} lua/modules/*.lua)
list(SORT SCREE_LUA_MODULES)
string(REPLACE ";" "|" SCREE_LUA_MODULE_ARG "${SCREE_LUA_MODULES}")
set(SCREE_LUA_MODULES_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/lua_modules.cpp)
add_custom_command(
  OUTPUT ${SCREE_LUA_MODULES_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SCREE_LUA_MODULES_CPP} -DROOT=${CMAKE_CURRENT_SOURCE_DIR} -DMODULES=${SCREE_LUA_MODULE_ARG}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_lua.cmake
  DEPENDS ${SCREE_LUA_MODULES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_lua.cmake
  COMMENT "Embedding the Lua modules: ${SCREE_LUA_MODULES}"
  VERBATIM)

# the Lua binding and CLI host
file(GLOB SCREE_LUA_SRC CONFIGURE_DEPENDS lua/*.cpp)
list(REMOVE_ITEM SCREE_LUA_SRC ${CMAKE_CURRENT_SOURCE_DIR}/lua/main.cpp)
add_library(scree_lua STATIC ${SCREE_LUA_SRC} ${SCREE_LUA_MODULES_CPP})
target_link_libraries(scree_lua PUBLIC scree_engine scree_render PkgConfig::LUA)
target_compile_options(scree_lua PRIVATE ${SCREE_WARN})
target_compile_definitions(scree_lua PRIVATE SCREE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

add_executable(scree lua/main.cpp)
target_link_libraries(scree PRIVATE scree_lua)
target_compile_options(scree PRIVATE ${SCREE_WARN})

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(SCREE_FUZZ)
  add_subdirectory(fuzz)
endif()
