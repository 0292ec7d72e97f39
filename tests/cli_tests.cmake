# CTest cases for the ccplan command line: exit codes (0 success / free, 1 no solution / in
# collision, 2 bad input) and a regular expression on what it prints.
#
# This file is two things: included by tests/CMakeLists.txt it registers the tests; run as
#   cmake -DCMD="exe|arg|arg" -DEXPECT_EXIT=n [-DEXPECT_REGEX=re] -P cli_tests.cmake
# it is the runner of one case ("|" separates the arguments, which may hold commas).

if(CMAKE_SCRIPT_MODE_FILE)
  string(REPLACE "|" ";" cmd "${CMD}")
  execute_process(COMMAND ${cmd} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT "${rc}" STREQUAL "${EXPECT_EXIT}")
    message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_EXIT}\ncommand: ${cmd}\nstdout: ${out}\nstderr: ${err}")
  endif()
  if(NOT "${EXPECT_REGEX}" STREQUAL "" AND NOT "${out}${err}" MATCHES "${EXPECT_REGEX}")
    message(FATAL_ERROR "output does not match '${EXPECT_REGEX}'\ncommand: ${cmd}\nstdout: ${out}\nstderr: ${err}")
  endif()
  return()
endif()

if(NOT TARGET ccplan_cli)
  return()
endif()

set(CCPLAN_CLI_TEST_RUNNER "${CMAKE_CURRENT_LIST_FILE}")
set(CCPLAN_SCENES "${PROJECT_SOURCE_DIR}/scenes")
set(CCPLAN_CORPUS "${PROJECT_SOURCE_DIR}/tests/fuzz/corpus")

# ccplan_cli_test(NAME EXIT REGEX ARGS...): runs `ccplan ARGS...`, expects exit code EXIT and
# (unless REGEX is "") stdout + stderr matching REGEX.
function(ccplan_cli_test name exit regex)
  list(JOIN ARGN "|" args)
  add_test(NAME cli.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:ccplan_cli>|${args}" "-DEXPECT_EXIT=${exit}"
                   "-DEXPECT_REGEX=${regex}" -P "${CCPLAN_CLI_TEST_RUNNER}")
  set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 60)
endfunction()

# check: METHOD.md's Example 1 start is free, its straight segment's midpoint hits the conductor.
ccplan_cli_test(check.example1_start_free 0 "\"valid\":true,\"clearance_mm\":34\\.4.*\"checker\":\"annulus\",\"closest\":\"conductor\",\"sphere\":18"
                check 1.57,2.36,1.10,3.93 --json)
ccplan_cli_test(check.example1_goal_free_text 0 "valid +yes.*closest +conductor" check 1.57,3.93,1.10,2.36)
ccplan_cli_test(check.example1_midpoint_collides 1 "\"valid\":false.*\"closest\":\"conductor\""
                check 1.57,3.145,1.10,3.145 --json)
ccplan_cli_test(check.fcl_default_scene 0 "\"checker\":\"fcl\".*\"representation_error_mm\":0\\.075"
                check 1.57,2.36,1.10,3.93 --checker fcl --json)
ccplan_cli_test(check.insulator_scene_picks_fcl 0 "\"checker\":\"fcl\",\"closest\":\"post_insulator\""
                check 1.40,2.20,1.00,3.80 --scene ${CCPLAN_SCENES}/gis550_insulators.json --json)
ccplan_cli_test(check.box_at_the_base_collides 1 "\"closest\":\"obstacles\\[0\\] \\(box\\)\""
                check 0,0,0,0 --scene ${CCPLAN_CORPUS}/box.json --json)
ccplan_cli_test(check.empty_scene_is_free 0 "\"clearance_mm\":null.*\"closest\":\"none\""
                check 0.5,1,0.5,1 --scene ${CCPLAN_CORPUS}/empty.json --json)
ccplan_cli_test(check.bad_scene_file 2 "bad_negative\\.json: obstacles\\[0\\]\\.radius: must be > 0 \\(got -1\\)"
                check 1,2,1,2 --scene ${CCPLAN_CORPUS}/bad_negative.json)
ccplan_cli_test(check.scene_syntax_error 2 "bad_syntax\\.json: .*invalid JSON"
                check 1,2,1,2 --scene ${CCPLAN_CORPUS}/bad_syntax.json)
ccplan_cli_test(check.missing_scene_file 2 "cannot open the scene file" check 1,2,1,2 --scene does-not-exist.json)
ccplan_cli_test(check.unknown_checker 2 "unknown checker 'ode'" check 1,2,1,2 --checker ode)
ccplan_cli_test(check.annulus_needs_a_cavity 2 "needs a scene with a cavity"
                check 1,2,1,2 --scene ${CCPLAN_CORPUS}/empty.json --checker annulus)
ccplan_cli_test(check.wrong_count 2 "expected 4 comma-separated numbers, got 3" check 1,2,3)
ccplan_cli_test(check.not_a_number 2 "'x' is not a number" check 1,x,1,2)
ccplan_cli_test(check.beyond_joint_limits 2 "theta1 = 3\\.0+ is outside" check 3.0,0,0,0)

# fk / ik / cables-to-q: 0 success, 1 no solution, 2 bad input.
ccplan_cli_test(fk.example1_start 0 "\"position\":\\[-195\\.7" fk 1.57,2.36,1.10,3.93 --json)
ccplan_cli_test(fk.bad_input 2 "'a' is not a number" fk 1,a,2,3)
ccplan_cli_test(fk.beyond_joint_limits 2 "outside" fk 0,0,2.5,0)
ccplan_cli_test(ik.example1_start_position 0 "solution" ik -195.35,109.28,110.14)
ccplan_cli_test(ik.unreachable 1 "no solution" ik 1000,0,0)
ccplan_cli_test(ik.bad_input 2 "expected 3 comma-separated numbers" ik 1,2)
ccplan_cli_test(ik.zero_axis 2 "zero vector" ik 0,0,300 --axis 0,0,0)
ccplan_cli_test(cables_to_q.example1_start 0 "\"q\":\\[1\\.57"
                cables-to-q 8.079213772791837,-10.98336007164437,2.904146298852529,4.805288479394292,-13.701395532127208,8.896107052732917 --json)
ccplan_cli_test(cables_to_q.beyond_limits 1 "outside" cables-to-q 20,20,-40,0,0,0)
ccplan_cli_test(cables_to_q.wrong_count 2 "expected 6 comma-separated numbers" cables-to-q 1,2,3)
