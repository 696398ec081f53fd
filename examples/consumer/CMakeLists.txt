# A program that uses the installed sjacert package (not its build tree):
#   cmake -S examples/consumer -B consumer -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build consumer && consumer/certify_nominal
cmake_minimum_required(VERSION 3.25)
project(sjacert_consumer LANGUAGES CXX)
# No C++ standard is set here: the package's targets require C++20 themselves.

find_package(sjacert CONFIG REQUIRED)
add_executable(certify_nominal certify_nominal.cpp)
target_link_libraries(certify_nominal PRIVATE sjacert::sjacert)
