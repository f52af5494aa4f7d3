# FDA FMU (FMI 2.0, model exchange + co-simulation), standalone CMake build.
#
#   cmake -S fda_fmu -B build && cmake --build build
#
# produces build/FDA.so (the shared library) and build/FDA.fmu (the packaged FMU,
# same layout as ngt_fullcar/fmu_build.py; that one also stores a source hash).
cmake_minimum_required(VERSION 3.13)
project(FDA LANGUAGES C)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

add_library(FDA SHARED FDA/model.c src/fmi2_glue.c)
set_target_properties(FDA PROPERTIES
  PREFIX ""
  C_STANDARD 99
  C_STANDARD_REQUIRED ON
  C_EXTENSIONS OFF
  C_VISIBILITY_PRESET hidden)
target_include_directories(FDA PRIVATE include FDA src)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(FDA PRIVATE -Wall -Wextra -Wpedantic -Werror -U_FORTIFY_SOURCE)
  if(NOT APPLE)
    target_link_options(FDA PRIVATE -Wl,--no-undefined)
  endif()
elseif(MSVC)
  target_compile_options(FDA PRIVATE /W4 /WX)
endif()
find_library(MATH_LIBRARY m)
if(MATH_LIBRARY)
  target_link_libraries(FDA PRIVATE ${MATH_LIBRARY})
endif()

# FMI 2 platform folder
if(WIN32)
  set(FMI_PLATFORM win64)
elseif(APPLE)
  set(FMI_PLATFORM darwin64)
elseif(CMAKE_SIZEOF_VOID_P EQUAL 4)
  set(FMI_PLATFORM linux32)
else()
  set(FMI_PLATFORM linux64)
endif()

# packaging: stage the FMU tree, then zip it
set(STAGE ${CMAKE_CURRENT_BINARY_DIR}/fmu_stage)
set(FMU_FILE ${CMAKE_CURRENT_BINARY_DIR}/FDA.fmu)
set(SRC ${CMAKE_CURRENT_SOURCE_DIR})
set(FMU_SOURCES
  ${SRC}/FDA/model.c ${SRC}/FDA/config.h ${SRC}/src/fmi2_glue.c ${SRC}/src/model.h
  ${SRC}/include/fmi2Functions.h ${SRC}/include/fmi2FunctionTypes.h
  ${SRC}/include/fmi2TypesPlatform.h)
add_custom_command(
  OUTPUT ${FMU_FILE}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${STAGE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${STAGE}/binaries/${FMI_PLATFORM}
          ${STAGE}/sources ${STAGE}/documentation
  COMMAND ${CMAKE_COMMAND} -E copy ${SRC}/FDA/modelDescription.xml ${STAGE}/
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:FDA> ${STAGE}/binaries/${FMI_PLATFORM}/
  COMMAND ${CMAKE_COMMAND} -E copy ${FMU_SOURCES} ${STAGE}/sources/
  COMMAND ${CMAKE_COMMAND} -E copy ${SRC}/FDA/readme.md ${STAGE}/documentation/
  COMMAND ${CMAKE_COMMAND} -E chdir ${STAGE} ${CMAKE_COMMAND} -E tar cf ${FMU_FILE} --format=zip
          modelDescription.xml binaries sources documentation
  DEPENDS FDA ${FMU_SOURCES} ${SRC}/FDA/modelDescription.xml ${SRC}/FDA/readme.md
  COMMENT "Packaging ${FMU_FILE}"
  VERBATIM)
add_custom_target(fmu ALL DEPENDS ${FMU_FILE})
