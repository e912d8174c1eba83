# A project outside granmod's tree that only knows find_package(granmod).
cmake_minimum_required(VERSION 3.25)
project(granmod_consumer LANGUAGES CXX)
find_package(granmod 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE granmod::theory granmod::dem)
