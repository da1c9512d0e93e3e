# Bullet with its inverse-dynamics library (MultiBodyTree), double precision.
#
# Defines the INTERFACE target `ropetrack::bullet_id`: include paths for Bullet and for the staged
# inverse-dynamics headers, BT_USE_DOUBLE_PRECISION, and the `-float64` libraries
#   BulletInverseDynamicsUtils BulletInverseDynamics BulletDynamics BulletCollision LinearMath
#   Bullet3Common.
# Debian ships those libraries (libbullet-extras-dev) without the .hpp headers; at configure time
# scripts/stage-bullet-id-headers.sh fetches the matching ones from Debian's `bullet` source
# package into the build tree (cached: nothing happens once staged). They are never committed.
# Link this target PRIVATE only: no public ropetrack header includes Bullet.
include_guard(GLOBAL)

find_package(Bullet REQUIRED)  # CMake's FindBullet (Debian's BulletConfig.cmake does not work)

set(ROPETRACK_BULLET_ID_INCLUDE_DIR ${PROJECT_BINARY_DIR}/_deps/bullet-inverse-dynamics/include
    CACHE INTERNAL "staged Bullet inverse-dynamics headers")
execute_process(
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/stage-bullet-id-headers.sh ${ROPETRACK_BULLET_ID_INCLUDE_DIR}
  RESULT_VARIABLE stage_result
  OUTPUT_VARIABLE stage_output
  ERROR_VARIABLE stage_error)
if(NOT stage_result EQUAL 0)
  message(FATAL_ERROR
    "Staging the Bullet inverse-dynamics headers failed (scripts/stage-bullet-id-headers.sh "
    "${ROPETRACK_BULLET_ID_INCLUDE_DIR}, exit status ${stage_result}). It needs libbullet-dev, "
    "dpkg-dev (scripts/setup.sh) and access to the Debian archive for `apt-get source bullet`.\n"
    "${stage_output}${stage_error}")
endif()
if(stage_output)
  message(STATUS "${stage_output}")
endif()
if(NOT EXISTS ${ROPETRACK_BULLET_ID_INCLUDE_DIR}/BulletInverseDynamics/MultiBodyTree.hpp OR
   NOT EXISTS ${ROPETRACK_BULLET_ID_INCLUDE_DIR}/InverseDynamics/btMultiBodyTreeCreator.hpp)
  message(FATAL_ERROR "Bullet inverse-dynamics headers missing in ${ROPETRACK_BULLET_ID_INCLUDE_DIR} "
                      "after staging; delete that folder and re-run cmake")
endif()

set(ropetrack_bullet_id_libs "")
foreach(lib BulletInverseDynamicsUtils BulletInverseDynamics BulletDynamics BulletCollision
            LinearMath Bullet3Common)
  find_library(ROPETRACK_BULLET_${lib}_FLOAT64 NAMES ${lib}-float64 REQUIRED)
  list(APPEND ropetrack_bullet_id_libs ${ROPETRACK_BULLET_${lib}_FLOAT64})
endforeach()

add_library(ropetrack_bullet_id INTERFACE)
add_library(ropetrack::bullet_id ALIAS ropetrack_bullet_id)
# The staged folder first: it holds the BulletInverseDynamics/ and InverseDynamics/ that
# /usr/include/bullet lacks (the installed ones have only *.h).
target_include_directories(ropetrack_bullet_id SYSTEM INTERFACE
  ${ROPETRACK_BULLET_ID_INCLUDE_DIR} ${BULLET_INCLUDE_DIRS})
target_compile_definitions(ropetrack_bullet_id INTERFACE BT_USE_DOUBLE_PRECISION)
target_link_libraries(ropetrack_bullet_id INTERFACE ${ropetrack_bullet_id_libs})
