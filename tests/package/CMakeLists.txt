# The installed package works for a consumer: install sjacert into a prefix inside the build
# tree, then configure, build and run examples/consumer against that prefix only (not the
# build tree).  Label "slow": it compiles a small project.
set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(_consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer)
add_test(NAME package.install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${_prefix})
add_test(NAME package.consumer_configure
  COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR}/examples/consumer -B ${_consumer}
          -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${_prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
add_test(NAME package.consumer_build COMMAND ${CMAKE_COMMAND} --build ${_consumer})
add_test(NAME package.consumer_run COMMAND ${_consumer}/certify_nominal)
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP sjacert_installed LABELS slow TIMEOUT 300)
set_tests_properties(package.consumer_configure PROPERTIES FIXTURES_REQUIRED sjacert_installed
                     FIXTURES_SETUP consumer_configured LABELS slow TIMEOUT 300)
set_tests_properties(package.consumer_build PROPERTIES FIXTURES_REQUIRED consumer_configured
                     FIXTURES_SETUP consumer_built LABELS slow TIMEOUT 600)
set_tests_properties(package.consumer_run PROPERTIES FIXTURES_REQUIRED consumer_built LABELS slow TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "bantam: (certified|not certified)")
