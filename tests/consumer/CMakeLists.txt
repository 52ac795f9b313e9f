# A downstream project: everything it knows about bigrasp comes from find_package.
cmake_minimum_required(VERSION 3.22)
project(bigrasp_consumer LANGUAGES CXX)
find_package(bigrasp 0.1 REQUIRED)
add_executable(bigrasp_consumer main.cc)
# bigrasp::plugin brings bigrasp::physics, bigrasp::gfo, Bullet (float64) and Eigen with it.
target_link_libraries(bigrasp_consumer PRIVATE bigrasp::plugin)
