# find_package(loopfield) from an installed tree: install into a scratch prefix, then build and
# run a small consumer project against it, as an engine's build would.
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(consumer_build ${CMAKE_CURRENT_BINARY_DIR}/consumer-build)
add_test(NAME Install.FindPackageConsumer
  COMMAND ${CMAKE_COMMAND}
    -DPROJECT_BINARY_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${prefix}
    -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DCONSUMER_BUILD=${consumer_build}
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(Install.FindPackageConsumer PROPERTIES TIMEOUT 600)
