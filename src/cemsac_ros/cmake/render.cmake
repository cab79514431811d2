## Videos: MuJoCo's renderer off-screen (OSMesa, no display needed), frames encoded by ffmpeg.
##   render_policy CHECKPOINT --env ENV -o run.mp4     a trained policy's episodes
##   render_bag BAG -o run.mp4                         the states recorded in a bag
find_library(OSMESA_LIBRARY OSMesa)
if(NOT OSMESA_LIBRARY)
  message(FATAL_ERROR "libOSMesa not found: apt-get install libosmesa6-dev (scripts/setup.sh installs it)")
endif()
add_library(cemsac_render STATIC src/render/offscreen_renderer.cpp src/render/video_writer.cpp)
target_link_libraries(cemsac_render mujoco_env_core ${OSMESA_LIBRARY})

add_executable(render_policy src/render/render_policy_main.cpp)
add_dependencies(render_policy ${catkin_EXPORTED_TARGETS})
target_include_directories(render_policy PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(render_policy cemsac_render cemsac_node)

add_executable(render_bag src/render/render_bag_main.cpp)
add_dependencies(render_bag ${catkin_EXPORTED_TARGETS})
target_include_directories(render_bag PRIVATE ${CEMSAC_PKG_DIR}/include ${catkin_INCLUDE_DIRS})
target_link_libraries(render_bag cemsac_render ${catkin_LIBRARIES})

install(TARGETS render_policy render_bag RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # a small checkpoint for the tests: a short in-process training run written as the node does
  add_executable(make_test_checkpoint test/render/make_test_checkpoint.cpp)
  target_include_directories(make_test_checkpoint PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(make_test_checkpoint cemsac_node)
  add_dependencies(tests make_test_checkpoint)
  # videos of a policy: frames, size, motion, overlay, refusals (no master needed)
  set(_render_xml "pyunit-render_policy.xml")
  catkin_run_tests_target("pyunit" "render_policy" "${_render_xml}"
    COMMAND "${PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/test/tools/run_unittest.py --xml ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${_render_xml} ${PROJECT_SOURCE_DIR}/test/render/test_render_policy.py"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/test/render
    DEPENDENCIES render_policy make_test_checkpoint
  )
  # rviz under Xvfb shows the robot (pixels); a bag replays to the live TF; render_bag of it
  add_rostest(test/render/rviz_view.test DEPENDENCIES env_server)
  add_rostest(test/render/bag_replay.test DEPENDENCIES env_server state_view render_bag)
endif()
