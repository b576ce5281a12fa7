# tenax_add_module(NAME SOURCES a.cc b.cc PUBLIC_DEPS ... PRIVATE_DEPS ...)
# One static library per module, exported as tenax::NAME. Include paths are rooted at src/ so
# headers are included as "tenax/<module>/<file>.h".
function(tenax_add_module NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(tenax_${NAME} STATIC ${ARG_SOURCES})
  add_library(tenax::${NAME} ALIAS tenax_${NAME})
  target_include_directories(tenax_${NAME} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(tenax_${NAME} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  # -Wno-restrict: GCC 12 warns falsely on std::string concatenation (GCC bug 105329).
  target_compile_options(tenax_${NAME} PRIVATE -Wall -Wextra -Wno-restrict)
endfunction()

# tenax_add_test(NAME SOURCES a_test.cc DEPS tenax::x ...)
# A GoogleTest executable registered with ctest. Tests run with the source dir as the working
# directory's parent known through TENAX_SOURCE_DIR, so fixtures in ../shared/data are found.
function(tenax_add_test NAME)
  if(NOT TENAX_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_options(${NAME} PRIVATE -Wall -Wextra -Wno-restrict)
  target_compile_definitions(${NAME} PRIVATE TENAX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${NAME} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endfunction()
