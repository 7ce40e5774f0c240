# A program that uses an installed skymbd: cmake -S examples/consumer -B b -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.20)
project(skymbd_consumer LANGUAGES CXX)
find_package(skymbd 0.1 REQUIRED)
add_executable(pendulum pendulum.cpp)
target_link_libraries(pendulum PRIVATE skymbd::skymbd)
