# Finds every dependency of bigrasp. Included by the build and by the installed
# bigraspConfig.cmake, so that consumers see exactly the targets the build used.
include(CMakeFindDependencyMacro)

find_dependency(Eigen3 3.3 NO_MODULE)
# Debian installs two NLoptConfig.cmake files; only the one in nlopt_cxx/ defines
# the C++ target, so hint it first.
find_dependency(NLopt CONFIG HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx)
if(NOT TARGET NLopt::nlopt_cxx)
  message(FATAL_ERROR "bigrasp needs NLopt's C++ API (Debian package libnlopt-cxx-dev)")
endif()
# qhull's reentrant C library (Debian package libqhull-dev): gfo's grasp quality metrics.
find_dependency(Qhull CONFIG)
find_dependency(fcl)
find_dependency(urdfdom)
find_dependency(yaml-cpp)
find_dependency(nlohmann_json 3)

# Debian ships Bullet's double-precision build as a plain variable file with
# paths relative to BULLET_ROOT_DIR; wrap it in an imported target.
if(NOT TARGET bigrasp_bullet_float64)
  find_file(BIGRASP_BULLET_FLOAT64_CONFIG BulletConfig-float64.cmake
            PATH_SUFFIXES lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/bullet lib/cmake/bullet)
  if(NOT BIGRASP_BULLET_FLOAT64_CONFIG)
    message(FATAL_ERROR "bigrasp needs Bullet's double-precision build "
                        "(BulletConfig-float64.cmake, Debian package libbullet-dev)")
  endif()
  include(${BIGRASP_BULLET_FLOAT64_CONFIG})
  set(_bigrasp_bullet_libs "")
  foreach(_lib LinearMath-float64 BulletCollision-float64 BulletDynamics-float64)
    find_library(_bigrasp_${_lib} ${_lib} HINTS ${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS} REQUIRED)
    list(PREPEND _bigrasp_bullet_libs ${_bigrasp_${_lib}})
  endforeach()
  add_library(bigrasp_bullet_float64 INTERFACE IMPORTED)
  set_target_properties(bigrasp_bullet_float64 PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS "BT_USE_DOUBLE_PRECISION"
    INTERFACE_LINK_LIBRARIES "${_bigrasp_bullet_libs}")
endif()
