# CTest cases for the ccplan command line: exit codes (0 success / free, 1 no solution / in
# collision, 2 bad input) and a regular expression on what it prints.
#
# This file is two things: included by tests/CMakeLists.txt it registers the tests; run as
#   cmake -DCMD="exe|arg|arg" -DEXPECT_EXIT=n [-DEXPECT_REGEX=re] -P cli_tests.cmake
# it is the runner of one case ("|" separates the arguments, which may hold commas).
# For commands that write files (plan --out DIR): -DCLEAN_DIR=DIR is removed before the run,
# -DEXPECT_FILE<i>=PATH -DEXPECT_FILE<i>_REGEX=re (i = 1..4) must exist and match, and
# -DABSENT_FILE=PATH must not exist afterwards.

if(CMAKE_SCRIPT_MODE_FILE)
  if(DEFINED CLEAN_DIR)
    file(REMOVE_RECURSE "${CLEAN_DIR}")
  endif()
  string(REPLACE "|" ";" cmd "${CMD}")
  execute_process(COMMAND ${cmd} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT "${rc}" STREQUAL "${EXPECT_EXIT}")
    message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_EXIT}\ncommand: ${cmd}\nstdout: ${out}\nstderr: ${err}")
  endif()
  if(NOT "${EXPECT_REGEX}" STREQUAL "" AND NOT "${out}${err}" MATCHES "${EXPECT_REGEX}")
    message(FATAL_ERROR "output does not match '${EXPECT_REGEX}'\ncommand: ${cmd}\nstdout: ${out}\nstderr: ${err}")
  endif()
  foreach(i 1 2 3 4)
    if(DEFINED EXPECT_FILE${i})
      if(NOT EXISTS "${EXPECT_FILE${i}}")
        message(FATAL_ERROR "${EXPECT_FILE${i}} was not written\ncommand: ${cmd}\nstdout: ${out}\nstderr: ${err}")
      endif()
      file(READ "${EXPECT_FILE${i}}" text)
      if(NOT "${text}" MATCHES "${EXPECT_FILE${i}_REGEX}")
        string(SUBSTRING "${text}" 0 2000 head)
        message(FATAL_ERROR "${EXPECT_FILE${i}} does not match '${EXPECT_FILE${i}_REGEX}'\nit begins: ${head}")
      endif()
    endif()
  endforeach()
  if(DEFINED ABSENT_FILE AND EXISTS "${ABSENT_FILE}")
    message(FATAL_ERROR "${ABSENT_FILE} should not have been written\ncommand: ${cmd}")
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

# ccplan_cli_out_test(NAME EXIT REGEX [FILES file re ...] [ABSENT file] ARGS ...): runs
# `ccplan ARGS... --out DIR` with a fresh DIR of its own under the build tree, then checks
# the FILES (names relative to DIR) against their regular expressions and that ABSENT is not
# there.
function(ccplan_cli_out_test name exit regex)
  cmake_parse_arguments(PARSE_ARGV 3 T "" "ABSENT" "FILES;ARGS")
  set(dir "${CMAKE_CURRENT_BINARY_DIR}/cli-out/${name}")
  list(APPEND T_ARGS --out "${dir}")
  list(JOIN T_ARGS "|" args)
  set(defs "-DCLEAN_DIR=${dir}")
  set(i 0)
  while(T_FILES)
    math(EXPR i "${i} + 1")
    list(POP_FRONT T_FILES file re)
    list(APPEND defs "-DEXPECT_FILE${i}=${dir}/${file}" "-DEXPECT_FILE${i}_REGEX=${re}")
  endwhile()
  if(T_ABSENT)
    list(APPEND defs "-DABSENT_FILE=${dir}/${T_ABSENT}")
  endif()
  add_test(NAME cli.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:ccplan_cli>|${args}" "-DEXPECT_EXIT=${exit}"
                   "-DEXPECT_REGEX=${regex}" ${defs} -P "${CCPLAN_CLI_TEST_RUNNER}")
  set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 120)
endfunction()

# check: docs/method.md's Example 1 start is free, its straight segment's midpoint hits the conductor.
ccplan_cli_test(check.example1_start_free 0 "\"valid\":true,\"clearance_mm\":34\\.4.*\"checker\":\"annulus\",\"closest\":\"conductor\",\"sphere\":18"
                check 1.57,2.36,1.10,3.93 --json)
ccplan_cli_test(check.example1_goal_free_text 0 "valid +yes.*closest +conductor" check 1.57,3.93,1.10,2.36)
ccplan_cli_test(check.example1_midpoint_collides 1 "\"valid\":false.*\"closest\":\"conductor\""
                check 1.57,3.145,1.10,3.145 --json)
ccplan_cli_test(check.fcl_default_scene 0 "\"checker\":\"fcl\".*\"representation_error_mm\":0\\.075"
                check 1.57,2.36,1.10,3.93 --checker fcl --json)
ccplan_cli_test(check.insulator_scene_picks_sdf 0 "\"checker\":\"sdf\""
                check 1.40,2.20,1.00,3.80 --scene ${CCPLAN_SCENES}/gis550_insulators.json --json)
ccplan_cli_test(check.insulator_scene_fcl_closest 0 "\"checker\":\"fcl\",\"closest\":\"post_insulator\""
                check 1.40,2.20,1.00,3.80 --scene ${CCPLAN_SCENES}/gis550_insulators.json --checker fcl --json)
ccplan_cli_test(check.sdf_cell_option 0 "\"checker\":\"sdf\""
                check 1.40,2.20,1.00,3.80 --scene ${CCPLAN_SCENES}/gis550_insulators.json --checker sdf:6 --json)
ccplan_cli_test(check.sdf_bad_cell 2 "sdf:CELL"
                check 1.40,2.20,1.00,3.80 --scene ${CCPLAN_SCENES}/gis550_insulators.json --checker sdf:x)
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

# plan --out DIR: path.csv, trajectory.csv (quintic time scaling, six cable commands per motor
# period) and summary.json; exit 1 unsolved, 2 bad input (one line, no files written).
set(_traj_header "^t,theta1,phi1,theta2,phi2,dl1_1,dl1_2,dl1_3,dl2_1,dl2_2,dl2_3[\r\n]+")
set(_ex1_first_row "${_traj_header}0,1\\.57,2\\.36,1\\.1,3\\.93,8\\.07921377[0-9]*,-10\\.9833600[0-9]*,")
ccplan_cli_out_test(plan.example1_out 0 "status solved.*wrote .*trajectory\\.csv"
                    FILES trajectory.csv "${_ex1_first_row}[^\r\n]*[\r\n]+0\\.05,"
                          path.csv "^theta1,phi1,theta2,phi2[\r\n]+1\\.57"
                          summary.json "\"status\": \"solved\".*\"trajectory_duration_s\": [1-9][0-9]*\\.[0-9]+,.*\"trajectory_period_s\": 0\\.05"
                    ARGS plan)
# The goal is the last row, at the total duration: --duration 30 s ends at t = 30.
ccplan_cli_out_test(plan.duration_and_period 0 "trajectory 30 s"
                    FILES trajectory.csv "${_traj_header}0,.*[\r\n]0\\.1,.*[\r\n]29\\.9,.*[\r\n]30,1\\.57,3\\.93,1\\.1,2\\.36,[^\r\n]*[\r\n]$"
                          summary.json "\"trajectory_duration_s\": 30\\.0,.*\"trajectory_period_s\": 0\\.1,"
                    ARGS plan --duration 30 --period 0.1)
ccplan_cli_out_test(plan.blend 0 "blended, 0 fell back"
                    FILES summary.json "\"trajectory_blended_pieces\": [1-9]"
                          trajectory.csv "${_ex1_first_row}"
                    ARGS plan --blend)
# A direct problem (Example 2: the straight motion is free) is one quintic.
ccplan_cli_out_test(plan.direct_is_one_quintic 0 "\"status\":\"solved\""
                    FILES summary.json "\"path_nodes\": 2,.*\"trajectory_pieces\": 1,"
                    ARGS plan --goal 1.40,2.20,1.00,3.80 --json)
ccplan_cli_out_test(plan.duration_too_short 2 "^ccplan: --duration 1 s is shorter than the 1[0-9]\\.[0-9]+ s"
                    ABSENT summary.json ARGS plan --duration 1)
ccplan_cli_out_test(plan.unsolved_writes_no_trajectory 1 "status invalid_start"
                    FILES summary.json "\"status\": \"invalid_start\"" ABSENT trajectory.csv
                    ARGS plan --start 1.57,3.145,1.10,3.145)
ccplan_cli_test(plan.zero_duration 2 "--duration must be > 0 and finite \\(got 0\\)" plan --duration 0)
ccplan_cli_test(plan.negative_duration 2 "--duration must be > 0" plan --duration -1)
ccplan_cli_test(plan.param_unknown 2 "planner parameter 'goal_bia' = '1': RRT has no such parameter \\(it has: goal_bias" plan --planner RRT --param goal_bia=1)
ccplan_cli_test(plan.param_malformed 2 "--param 'goal_bias': expected NAME=VALUE" plan --planner RRT --param goal_bias)
ccplan_cli_test(plan.param_for_irrt 2 "irrt takes its parameters from PlanOptions::irrt" plan --param delta=1)
ccplan_cli_test(plan.range_for_irrt 2 "range is not IRRT-Connect's step: set irrt.delta" plan --range 1)
ccplan_cli_test(plan.param_goal_bias 0 "solved" plan --planner RRT --param goal_bias=0.2 --range 0.8)
ccplan_cli_test(plan.zero_period 2 "--period must be > 0 and finite \\(got 0\\)" plan --period 0)
ccplan_cli_test(plan.nan_period 2 "--period must be > 0 and finite \\(got nan\\)" plan --period nan)
# With --json every outcome is one JSON object on stdout (keys sorted), bad input included.
ccplan_cli_test(plan.start_beyond_limits 2 "^\\{\"message\":\"start: theta1 = 2\\.50* is outside[^\n]*\"status\":\"out_of_bounds\"\\}\nccplan: start: theta1"
                plan --start 2.5,0,0,0 --json)
ccplan_cli_test(plan.json_parse_error 2 "^\\{\"message\":\"--start: 'abc' is not a number\",\"status\":\"invalid_input\"\\}"
                plan --start abc --json)
ccplan_cli_test(check.json_bad_input 2 "^\\{\"message\":\"configuration: .*\"status\":\"invalid_input\"\\}"
                check 1,2 --json)
# Options that shape only the --out files are refused without it, never ignored.
ccplan_cli_test(plan.duration_needs_out 2 "--duration shapes the trajectory: it needs --out DIR or --stream" plan --duration 30)
ccplan_cli_test(plan.blend_needs_out 2 "--blend shapes the trajectory: it needs --out DIR or --stream" plan --blend)
# Safe by default: the checker sees the whole scene; annulus on 3-D obstacles only on request.
ccplan_cli_test(plan.insulators_default_checker_sees_obstacles 0 "\"checker\":\"sdf\".*\"obstacles_ignored\":false"
                plan --goal 1.40,2.20,1.00,3.80 --scene ${CCPLAN_SCENES}/gis550_insulators.json --json)
ccplan_cli_test(plan.insulators_annulus_refused 2 "cannot see the 5 3-D obstacle\\(s\\).*--ignore-obstacles"
                plan --goal 1.40,2.20,1.00,3.80 --scene ${CCPLAN_SCENES}/gis550_insulators.json --checker annulus)
ccplan_cli_test(plan.insulators_annulus_ignored_on_request 0 "\"checker\":\"annulus\".*\"obstacles_ignored\":true"
                plan --goal 1.40,2.20,1.00,3.80 --scene ${CCPLAN_SCENES}/gis550_insulators.json --checker annulus
                --ignore-obstacles --json)
ccplan_cli_test(check.insulators_annulus_refused 2 "cannot see"
                check 1.40,2.20,1.00,3.80 --scene ${CCPLAN_SCENES}/gis550_insulators.json --checker annulus)
ccplan_cli_test(plan.help 0 "--period FLOAT=0\\.05.*--duration FLOAT.*--blend" plan --help)
foreach(cmd fk ik cables-to-q check check-motion)
  ccplan_cli_test(${cmd}.help 0 "Usage: .*${cmd}" ${cmd} --help)
endforeach()

# Hardening: every bad input gets exit 2 and a short message, at once.
ccplan_cli_test(check.deep_nesting_scene 2 "deep_nesting\\.json: arrays and objects nested deeper than 64"
                check 1.57,2.36,1.10,3.93 --scene ${CCPLAN_CORPUS}/deep_nesting.json)
ccplan_cli_test(check.huge_number_scene 2 "huge_numbers\\.json: cavity\\.center\\[0\\]: must be within"
                check 1.57,2.36,1.10,3.93 --scene ${CCPLAN_CORPUS}/huge_numbers.json)
ccplan_cli_test(check.directory_scene 2 "is a directory, not a scene file" check 1.57,2.36,1.10,3.93 --scene ${CCPLAN_SCENES})
ccplan_cli_test(check.stdin_scene 2 "standard input is not supported" check 1.57,2.36,1.10,3.93 --scene -)
ccplan_cli_test(check.device_scene 2 "not a regular file" check 1.57,2.36,1.10,3.93 --scene /dev/zero)
ccplan_cli_test(check.below_motion_floor 1 "\"valid\":false,\"clearance_mm\":0\\.02.*\"floor_mm\":0\\.1"
                check 1.6018878173828126,3.638560180664063,1.166741943359375,2.18498779296875 --json)
ccplan_cli_test(plan.goal_below_motion_floor 1 "status invalid_goal: goal has clearance 0\\.028 mm, below .* floor of 0\\.100 mm"
                plan --goal 1.6018878173828126,3.638560180664063,1.166741943359375,2.18498779296875)
# Example 1's D_q = pi lies between T2 and T1, so eps = 1.6 Delta: 0.8 rad with the paper's
# Delta 0.5 (--paper), 4.8 rad with the tuned default Delta 3.
ccplan_cli_test(plan.paper_preset_step 0 "\"step_eps\":0\\.8(0*[0-9])?[,}]" plan --paper --json)
ccplan_cli_test(plan.default_step 0 "\"step_eps\":4\\.8(0*[0-9])?[,}]" plan --json)
ccplan_cli_test(plan.huge_time_limit 0 "status solved" plan --time-limit 1e10)
ccplan_cli_test(plan.infinite_time_limit 0 "status solved" plan --time-limit inf)
ccplan_cli_test(plan.zero_time_limit 2 "^ccplan: time limit must be > 0 s" plan --time-limit 0)
ccplan_cli_test(plan.nan_time_limit 2 "^ccplan: time limit must be > 0 s" plan --time-limit nan)
ccplan_cli_test(plan.unreproducible_planner_says_so 0 "\"reproducible\":false" plan --planner KPIECE1 --json)
ccplan_cli_test(plan.out_dash 2 "--out -: writing to standard output is not supported" plan --out -)
ccplan_cli_test(check_motion.zero_floor 2 "clearance floor must be finite and >= 0\\.001"
                check-motion 1.57,2.36,1.10,3.93 1.40,2.20,1.00,3.80 --floor 0)
ccplan_cli_test(cables_to_q.huge_change 2 "^ccplan: cable change 1 is beyond \\+-1e6 mm" cables-to-q -1e308,0,0,0,0,0)
ccplan_cli_out_test(plan.tiny_period_prints_and_writes_nothing 2 "^ccplan: period 1e-07 s gives more than 1e8 samples"
                    ABSENT path.csv ARGS plan --period 1e-7)
# --out all-or-nothing under failures, signals and full outputs; empty option values.
add_test(NAME cli.out_all_or_nothing COMMAND bash "${CMAKE_CURRENT_LIST_DIR}/cli_out_atomic.sh"
                                             "$<TARGET_FILE:ccplan_cli>" "${CMAKE_CURRENT_BINARY_DIR}/cli-out/atomic")
set_tests_properties(cli.out_all_or_nothing PROPERTIES LABELS cli TIMEOUT 300)
# Robot files and streaming (docs/robot-file.md, docs/streaming.md).
set(_stream "${PROJECT_SOURCE_DIR}/tests/stream")
set(_robots "${PROJECT_SOURCE_DIR}/robots")
ccplan_cli_test(stream.dry_run_valid 0 "20 rows, 6 cables" stream --dry-run ${_stream}/example1_head.csv)
ccplan_cli_test(stream.dry_run_nan 2 "^ccplan: [^\n]*nan_row7_dl1_2\\.csv: row 7, dl1_2: setpoint is not finite" stream --dry-run ${_stream}/nan_row7_dl1_2.csv)
ccplan_cli_test(stream.dry_run_jump 2 "row 12, dl2_3: jump of 0\\.8[0-9]* mm in 0\\.05 s exceeds" stream --dry-run ${_stream}/jump_row12_dl2_3.csv)
ccplan_cli_test(stream.dry_run_range 2 "row 3, dl1_1: setpoint 40 mm is outside the cable's range" stream --dry-run ${_stream}/range_row3_dl1_1.csv)
ccplan_cli_test(stream.dry_run_slower_cable 2 "row [0-9]+, dl[12]_[123]: jump of [0-9.]+ mm in 0\\.05 s exceeds the 0\\.052 mm the cable velocity limit 1 mm/s allows" stream --dry-run --cable-velocity 1 ${_stream}/example1_head.csv)
ccplan_cli_test(stream.wrong_robot 2 "do not match the robot's dl1_1,dl1_2,dl1_3,dl1_4" stream --dry-run --robot ${_robots}/four_cable.json ${_stream}/example1_head.csv)
ccplan_cli_test(stream.bad_robot 2 "bad_robot\\.json: segments\\[0\\]\\.rigid_length: must be >= 0 \\(got -1\\)" stream --dry-run --robot ${_stream}/bad_robot.json ${_stream}/example1_head.csv)
ccplan_cli_test(stream.missing_file 2 "no_such\\.csv: cannot open the trajectory file" stream --dry-run ${_stream}/no_such.csv)
ccplan_cli_test(stream.bad_device 2 "^ccplan: serial device /nonexistent/ttyUSB0: No such file or directory" stream --device /nonexistent/ttyUSB0 ${_stream}/example1_head.csv)
ccplan_cli_test(stream.not_a_tty 2 "serial device /dev/null: not a serial device" stream --device /dev/null ${_stream}/example1_head.csv)
ccplan_cli_test(stream.no_device 2 "exactly one of --device DEV and --udp HOST:PORT" stream ${_stream}/example1_head.csv)
ccplan_cli_test(stream.bad_udp 2 "udp 127\\.0\\.0\\.1:99999: '99999' is not a port number" stream --udp 127.0.0.1:99999 ${_stream}/example1_head.csv)
ccplan_cli_test(plan.bad_robot 2 "bad_robot\\.json: segments\\[0\\]\\.rigid_length" plan --robot ${_stream}/bad_robot.json)
ccplan_cli_test(plan.bad_limit 2 "--cable-velocity must be > 0 and finite" plan --cable-velocity -1)
ccplan_cli_test(plan.robot_file 0 "status solved" plan --robot ${_robots}/prototype.json)
ccplan_cli_test(plan.bad_stream_device 2 "serial device /nonexistent/tty: No such file" plan --stream /nonexistent/tty)
ccplan_cli_test(fk.four_cable_robot 0 "cable changes +\\(8\\.079, -8\\.018, -8\\.079, 8\\.018, 8\\.018, -11\\.358, -8\\.018, 11\\.358\\)" fk 1.57,2.36,1.10,3.93 --robot ${_robots}/four_cable.json)
ccplan_cli_test(check.bad_robot 2 "bad_robot\\.json" check 1.57,2.36,1.10,3.93 --robot ${_stream}/bad_robot.json)
ccplan_cli_test(stream.help 0 "Usage: .*stream.*--dry-run" stream --help)
ccplan_cli_out_test(plan.four_cable_robot 0 "status solved"
                    FILES trajectory.csv "^t,theta1,phi1,theta2,phi2,dl1_1,dl1_2,dl1_3,dl1_4,dl2_1,dl2_2,dl2_3,dl2_4[\r\n]"
                    ARGS plan --robot ${_robots}/four_cable.json --goal 1.40,2.20,1.00,3.80)
# plan --out DIR also writes view.html (the interactive 3-D view, plotly.js inline); --no-view
# opts out; a plotly.js that cannot be read is a warning naming the fix (exit code unchanged).
if(CCPLAN_PLOTLY_JS)
  ccplan_cli_out_test(plan.view 0 "wrote .*/view\\.html"
                      FILES view.html "^<!DOCTYPE html>[\r\n]+<html.*id=\"ccplan-data\">{\"arm_faces\":{\"i\":\\[0,.*\"frames\":\\[{\"clearance\":[0-9]"
                      ARGS plan)
endif()
ccplan_cli_out_test(plan.no_view 0 "status solved" FILES path.csv "^theta1" ABSENT view.html ARGS plan --no-view)
ccplan_cli_out_test(plan.view_without_plotly_js 0
                    "warning: .*view\\.html not written: cannot read plotly\\.js from '/nonexistent/plotly\\.min\\.js'.*--no-view"
                    FILES summary.json "\"status\": \"solved\"" ABSENT view.html ARGS plan)
set_tests_properties(cli.plan.view_without_plotly_js PROPERTIES ENVIRONMENT CCPLAN_PLOTLY_JS=/nonexistent/plotly.min.js)
