"""im3hrl's analysis of result files (docs/results-format.md): statistics, figures, reports.

Library modules (raise, never print or exit):
  results     reading and checking result files; ResultFileError, UsageError (InputError)
  stats       curve measures, mean ± sample std, rliable IQM / bootstrap CIs / performance
              profiles, tests between methods (Welch, Mann-Whitney, exact permutation,
              sign-flip, Wilcoxon signed-rank), Holm's correction
  study       a result file as a study: methods, seeds and per-seed measures
  report      the report's tables, report.md and the CSV files
  spec_check  whether result files are runs of one study
  cli         what the tools share: --out checks, and InputError -> one line, exit 2
Command-line tools (run from the repository root as /usr/bin/python3 -m analysis.TOOL, or by
path, /usr/bin/python3 analysis/TOOL.py, from any folder):
  figures          every figure and table of the studies in result files
  compare_methods  methods of result files side by side: curves, episodes to a threshold, sweeps
  plot_results     success and curriculum figures of any result file
  plot_im3hrl      IM3HRL's own diagnostics (model error, proposals, relabeling)
Bad input (a file results.py refuses, a bad argument) is one line on stderr and exit 2.
"""
