# Packaging: the udev rules against the machine's installed rule files, the man pages and the bash
# completion against --help, the .deb (built by cpack, extracted, inspected; its maintainer scripts;
# a C++ consumer of its pkg-config and CMake files), the Python types' bot_core scheme, and the
# lcm-spy plugins and ropetrack-spy under Xvfb.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(ROPETRACK_XVFB_RUN xvfb-run REQUIRED)
set(here ${CMAKE_CURRENT_SOURCE_DIR})
set(package_dir ${PROJECT_BINARY_DIR}/package)

# udev: our file sorts before every installed rule file matching our ids (Debian's
# 60-libopenni2-0.rules and 60-libfreenect0.5.rules must be among them), MODE/GROUP final (:=).
set(udev_rules ${PROJECT_SOURCE_DIR}/systemd/udev/${ROPETRACK_UDEV_RULES_NAME})
add_test(NAME packaging.udev_rules_sort_before_debian_rules
         COMMAND ${Python3_EXECUTABLE} ${here}/check_udev_rules.py ${udev_rules} --installed-name ${ROPETRACK_UDEV_RULES_NAME}
                 --dpkg-package libopenni2-0 --dpkg-package libfreenect0.5)
# The same check must fail for the same rules under a name that sorts after Debian's.
add_test(NAME packaging.udev_order_check_fails_for_a_70_name
         COMMAND ${Python3_EXECUTABLE} ${here}/check_udev_rules.py ${udev_rules} --installed-name 70-ropetrack-cameras.rules
                 --dpkg-package libopenni2-0 --expect-order-violation)
# What `ropetrack devices --udev-rules` prints (and tells users to install) is the shipped file.
add_test(NAME packaging.udev_rules_printed_by_ropetrack_devices_are_the_shipped_file
         COMMAND sh -c "$<TARGET_FILE:ropetrack> devices --udev-rules | diff -u ${udev_rules} -")

add_test(NAME packaging.man_pages_and_bash_completion
         COMMAND ${Python3_EXECUTABLE} ${here}/check_docs.py --ropetrack $<TARGET_FILE:ropetrack> --ropetrackd $<TARGET_FILE:ropetrackd>
                 --man-dir ${ROPETRACK_MAN_DIR} --completion ${ROPETRACK_BASH_COMPLETION})

# The Python types of the build tree (the .deb's are checked below too).
add_test(NAME packaging.python_types_without_top_level_bot_core
         COMMAND ${Python3_EXECUTABLE} ${here}/check_deb.py python --types ${ROPETRACK_LCM_PYTHON_DIR})

# The .deb: one cpack run (fixture), then checks of what it holds. Only a tree configured for
# /usr makes a .deb (the presets do; packaging/cpack_project_config.cmake refuses others).
# The .deb is made from a build with every camera back end (its Depends are checked for them).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr" AND ROPETRACK_WITH_OPENNI2 AND ROPETRACK_WITH_FREENECT)
  add_test(NAME packaging.deb_build
           COMMAND ${Python3_EXECUTABLE} ${here}/check_deb.py build --cpack ${CMAKE_CPACK_COMMAND}
                   --config ${PROJECT_BINARY_DIR}/CPackConfig.cmake --out ${package_dir})
  set_tests_properties(packaging.deb_build PROPERTIES FIXTURES_SETUP ropetrack_deb TIMEOUT 600 RESOURCE_LOCK ropetrack_package_dir)
  add_test(NAME packaging.deb_layout
           COMMAND ${Python3_EXECUTABLE} ${here}/check_deb.py layout --out ${package_dir} --source ${PROJECT_SOURCE_DIR}
                   --udev-name ${ROPETRACK_UDEV_RULES_NAME} --version ${PROJECT_VERSION})
  add_test(NAME packaging.deb_maintainer_scripts
           COMMAND ${Python3_EXECUTABLE} ${here}/check_deb.py scripts --out ${package_dir})
  add_test(NAME packaging.deb_lcmtypes_consumer
           COMMAND ${Python3_EXECUTABLE} ${here}/check_deb.py consumer --out ${package_dir} --source ${PROJECT_SOURCE_DIR}
                   --cmake ${CMAKE_COMMAND} --version ${PROJECT_VERSION})
  add_test(NAME packaging.deb_python_types
           COMMAND ${Python3_EXECUTABLE} ${here}/check_deb.py python --types ${package_dir}/root/usr/lib/python3/dist-packages)
  set_tests_properties(packaging.deb_layout packaging.deb_maintainer_scripts packaging.deb_lcmtypes_consumer
                       packaging.deb_python_types PROPERTIES FIXTURES_REQUIRED ropetrack_deb RESOURCE_LOCK ropetrack_package_dir)
  set_tests_properties(packaging.deb_lcmtypes_consumer PROPERTIES TIMEOUT 300)
else()
  add_test(NAME packaging.deb COMMAND ${CMAKE_COMMAND} -E echo
           "skipped: this tree's CMAKE_INSTALL_PREFIX is ${CMAKE_INSTALL_PREFIX}; the .deb needs /usr (cmake --preset release)")
  set_tests_properties(packaging.deb PROPERTIES SKIP_REGULAR_EXPRESSION "skipped:")
endif()

# lcm-spy: the plugins rendered under Xvfb, and ropetrack-spy starting lcm.spy.Spy.
set(spy_test_classes ${CMAKE_CURRENT_BINARY_DIR}/java-classes)
set(spy_classpath ${LCM_JAR}:/usr/share/java/jchart2d.jar:${ROPETRACK_TYPES_JAR}:${ROPETRACK_BOT_CORE_COMPAT_JAR})
add_custom_command(
  OUTPUT ${spy_test_classes}/SpyPluginTest.class
  COMMAND ${CMAKE_COMMAND} -E make_directory ${spy_test_classes}
  COMMAND ${Java_JAVAC_EXECUTABLE} -Xlint:all -Werror --release 11 -cp ${spy_classpath} -d ${spy_test_classes}
          ${here}/java/SpyPluginTest.java
  DEPENDS ${here}/java/SpyPluginTest.java ${ROPETRACK_TYPES_JAR} ${ROPETRACK_BOT_CORE_COMPAT_JAR}
  COMMENT "javac: SpyPluginTest"
  VERBATIM)
add_custom_target(ropetrack_spy_plugin_test ALL DEPENDS ${spy_test_classes}/SpyPluginTest.class)
add_test(NAME packaging.lcmspy_plugins_render_under_xvfb
         COMMAND ${ROPETRACK_XVFB_RUN} -a -s "-screen 0 1280x1024x24"
                 java -cp ${spy_test_classes}:${spy_classpath} SpyPluginTest ${CMAKE_CURRENT_BINARY_DIR}/spy-plugin-images)
add_test(NAME packaging.ropetrack_spy_starts_lcm_spy
         COMMAND bash ${here}/check_spy_wrapper.sh ${ROPETRACK_SPY_BUILD_TREE} ${spy_test_classes}:${spy_classpath}
                 ${CMAKE_CURRENT_BINARY_DIR}/spy-wrapper)
# One Xvfb at a time: `xvfb-run -a` picks a free display number racily when two start together.
set_tests_properties(packaging.lcmspy_plugins_render_under_xvfb packaging.ropetrack_spy_starts_lcm_spy PROPERTIES
                     TIMEOUT 180 RESOURCE_LOCK xvfb_display)

get_property(packaging_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${packaging_tests} PROPERTIES LABELS packaging)
