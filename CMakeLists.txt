cmake_minimum_required(VERSION 3.22)
project(bigrasp VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Grasp force optimisation for bimanual grasps, validated in Bullet")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BIGRASP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BIGRASP_BUILD_BENCHMARKS "Build the Google Benchmark programs in bench/" OFF)
option(BIGRASP_BUILD_TESTS "Build the tests" ON)
option(BIGRASP_WERROR "Treat warnings in project code as errors (CI sets this)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(scripts/cmake/bigraspDependencies.cmake)
find_package(CLI11 REQUIRED)
# The post-processing scripts and their tests need Debian's python3 with python3-numpy and
# python3-matplotlib (scripts/setup installs them). A python3 earlier in PATH (pyenv's, say)
# may have neither, so the search starts in /usr; -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_ROOT_DIR AND NOT DEFINED Python3_EXECUTABLE)
  set(Python3_ROOT_DIR /usr)
endif()
find_package(Python3 COMPONENTS Interpreter REQUIRED)
# scripts/reproduce reads this from the cache to run the same interpreter.
set(BIGRASP_PYTHON3 "${Python3_EXECUTABLE}" CACHE INTERNAL "the Python CMake found")

# Warning and sanitizer flags for project targets only, never for dependencies.
add_library(bigrasp_warnings INTERFACE)
target_compile_options(bigrasp_warnings INTERFACE
  $<BUILD_INTERFACE:-Wall -Wextra -Wpedantic $<$<BOOL:${BIGRASP_WERROR}>:-Werror>>)
if(BIGRASP_SANITIZE)
  target_compile_options(bigrasp_warnings INTERFACE
    $<BUILD_INTERFACE:-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined>)
  target_link_options(bigrasp_warnings INTERFACE
    $<BUILD_INTERFACE:-fsanitize=address,undefined>)
endif()

# Usage: bigrasp_add_library(<name> [DIR <dir>] DEPS ... PRIVATE_DEPS ...): the library
# bigrasp::<name> (exported as <name>) from <dir>/src/*.cc, with the public headers of
# <dir>/include/. <dir> is <name> unless given (plugin/ holds several libraries).
function(bigrasp_add_library name)
  cmake_parse_arguments(ARG "" "DIR" "DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_DIR)
    set(ARG_DIR ${name})
  endif()
  file(GLOB _sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${ARG_DIR}/src/*.cc)
  add_library(bigrasp_${name} ${_sources})
  add_library(bigrasp::${name} ALIAS bigrasp_${name})
  set_target_properties(bigrasp_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME bigrasp_${name})
  target_include_directories(bigrasp_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/${ARG_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(bigrasp_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} bigrasp_warnings)
  target_compile_features(bigrasp_${name} PUBLIC cxx_std_17)
  install(TARGETS bigrasp_${name} EXPORT bigraspTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${ARG_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

add_subdirectory(gfo)
add_subdirectory(physics)
add_subdirectory(plugin)

install(TARGETS bigrasp_warnings EXPORT bigraspTargets)
install(EXPORT bigraspTargets NAMESPACE bigrasp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bigrasp)
configure_package_config_file(scripts/cmake/bigraspConfig.cmake.in
  ${PROJECT_BINARY_DIR}/bigraspConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bigrasp)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/bigraspConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/bigraspConfig.cmake ${PROJECT_BINARY_DIR}/bigraspConfigVersion.cmake
              scripts/cmake/bigraspDependencies.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bigrasp)

if(BIGRASP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BIGRASP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(examples)
