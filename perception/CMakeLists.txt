# strata::perception — rendered AprilTag scenes, detection, calibrated attributes, grounding.
# Debian's per-module OpenCV -dev packages ship no OpenCVConfig.cmake (libopencv-dev does): use it
# when present, else find the four modules' headers and libraries directly.
# Not imgcodecs: its ~120 shared libraries (GDAL, GDCM, OpenEXR, ...) cost every process about
# 0.1 s to load; image files go through libpng and libjpeg (image_io.cpp).
set(STRATA_OPENCV_MODULES core imgproc calib3d)
find_package(OpenCV QUIET COMPONENTS ${STRATA_OPENCV_MODULES})
if(NOT OpenCV_FOUND)
  find_path(STRATA_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  set(OpenCV_INCLUDE_DIRS ${STRATA_OPENCV_INCLUDE_DIR})
  set(OpenCV_LIBS)
  foreach(m ${STRATA_OPENCV_MODULES})
    find_library(STRATA_OPENCV_${m} opencv_${m} REQUIRED)
    list(APPEND OpenCV_LIBS ${STRATA_OPENCV_${m}})
  endforeach()
  set(STRATA_OPENCV_DEPENDENCY "")
else()
  set(STRATA_OPENCV_DEPENDENCY "find_dependency(OpenCV COMPONENTS ${STRATA_OPENCV_MODULES})")
endif()
find_package(Ceres REQUIRED)
find_package(nlohmann_json REQUIRED)
# Debian's libapriltag-dev ships a CMake package (apriltag::apriltag) in /usr/share/apriltag/cmake.
find_package(apriltag REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)

file(GLOB_RECURSE STRATA_PERCEPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
strata_add_layer(perception SOURCES ${STRATA_PERCEPTION_SOURCES}
  DEPS strata::logic strata::world ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  PRIVATE_DEPS Ceres::ceres apriltag::apriltag PNG::PNG JPEG::JPEG)
target_include_directories(strata_perception SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# What an installed strata's config must find for this layer (see cmake/strataConfig.cmake.in).
set(STRATA_CONFIG_DEPENDENCIES "
${STRATA_OPENCV_DEPENDENCY}
find_dependency(Ceres)
find_dependency(nlohmann_json)
find_dependency(apriltag)
find_dependency(PNG)
find_dependency(JPEG)
" PARENT_SCOPE)
