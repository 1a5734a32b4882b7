# Script tests of the tools in tools/ on short outputs of the real binary. Each skips (77) when
# Debian's /usr/bin/python3 lacks the packages they need (python3-matplotlib, python3-h5py,
# python3-numpy).
# The figure tool (tools/plot_figures.py).
add_test(NAME tools_plot_figures_short_trace
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_figures.sh $<TARGET_FILE:cranebench>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_plot_figures_short_trace PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
# The report generators: scripts/rig_effects.sh -> tools/rig_effects_report.py, and
# tools/make_report.py, on 20 s runs on the fast path.
add_test(NAME tools_reports
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_reports.sh $<TARGET_FILE:cranebench>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_reports PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
                     ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
# Robustness maps and Pareto figures (tools/robustness_figures.py): synthetic sweep outputs with
# failed and "never" runs, a tiny real sweep of the binary, determinism, every error message.
add_test(NAME tools_robustness_figures
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_robustness_figures.sh
                 $<TARGET_FILE:cranebench> ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_robustness_figures PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
# The convergence figure of `cranebench tune` (tools/plot_tune.py) from a short tune's log.
add_test(NAME tools_plot_tune
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_tune.sh $<TARGET_FILE:cranebench>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_plot_tune PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
# The statistics and tables of the fair comparison's report (tools/fair_comparison_report.py):
# bootstrap intervals, the held-out objective J and its terms, the per-window paired differences
# and shares, the bound flag, the convergence verdict, the generated claims and the refusal of
# unpaired draws on synthetic runs.
add_test(NAME tools_fair_comparison_report
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_fair_comparison_report.sh
                 $<TARGET_FILE:cranebench> ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_fair_comparison_report PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                     ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
