# The perception tests write their images with OpenCV's codecs (the library does without them:
# perception/image_io.cpp), which also checks strata's decoder against OpenCV's.
find_library(STRATA_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)
target_link_libraries(perception_tests PRIVATE ${STRATA_OPENCV_IMGCODECS})
# The perception tests draw AprilTag 36h11 markers with OpenCV's own generator (cv::aruco, in
# Debian's libopencv-contrib-dev) to check that strata detects tags it did not render itself.
find_path(STRATA_OPENCV_ARUCO_INCLUDE opencv2/aruco.hpp PATH_SUFFIXES opencv4)
find_library(STRATA_OPENCV_ARUCO opencv_aruco)
if(STRATA_OPENCV_ARUCO_INCLUDE AND STRATA_OPENCV_ARUCO)
  target_link_libraries(perception_tests PRIVATE ${STRATA_OPENCV_ARUCO})
  target_compile_definitions(perception_tests PRIVATE STRATA_HAVE_ARUCO=1)
else()
  message(STATUS "OpenCV aruco not found (libopencv-contrib-dev): the perception test of foreign markers is skipped")
endif()
