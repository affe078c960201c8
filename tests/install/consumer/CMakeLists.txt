# A separate project that uses an installed armctl through find_package.
cmake_minimum_required(VERSION 3.25)
project(armctl_consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(armctl REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE armctl::armctl)
