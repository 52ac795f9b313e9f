bigrasp_add_library(physics DEPS bigrasp::gfo bigrasp_bullet_float64
                    PRIVATE_DEPS fcl urdfdom::urdfdom_model yaml-cpp)

# Convex decomposition of non-convex mesh objects: HACD from Bullet's Extras (Debian package
# libbullet-extras-dev; the library is independent of btScalar).
find_library(BIGRASP_HACD_LIBRARY NAMES HACD-float64 HACD REQUIRED)
find_path(BIGRASP_HACD_INCLUDE_DIR HACD/hacdHACD.h PATH_SUFFIXES bullet REQUIRED)
target_include_directories(bigrasp_physics SYSTEM PRIVATE ${BIGRASP_HACD_INCLUDE_DIR})
target_link_libraries(bigrasp_physics PRIVATE ${BIGRASP_HACD_LIBRARY})
