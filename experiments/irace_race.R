# irace 3.5 itself, for experiments/irace_comparison.py: races a parameter file with the
# experiments of every race step sent to the Python harness over a localhost socket.
#
# Rscript experiments/irace_race.R PORT PARAMETER_FILE BUDGET SEED EXEC_DIR
#
# Protocol (one line each): we send the count n, then n lines "instance<TAB>seed<TAB>command
# line"; the harness answers n costs. At the end we send "BEST" and the best's command line.

arguments <- commandArgs(trailingOnly = TRUE)
port <- as.integer(arguments[1])
parameter_file <- arguments[2]
budget <- as.integer(arguments[3])
seed <- as.integer(arguments[4])
exec_dir <- arguments[5]

suppressMessages(library(irace))
connection <- socketConnection("127.0.0.1", port, blocking = TRUE, open = "r+",
                               timeout = 86400)

command_line <- function(configuration, switches) {
  trimws(buildCommandLine(unlist(configuration), switches))
}

run_experiments <- function(experiments, exec.target.runner, scenario, target.runner) {
  lines <- vapply(experiments, function(experiment) {
    paste(experiment$instance, experiment$seed,
          command_line(experiment$configuration, experiment$switches), sep = "\t")
  }, "")
  writeLines(c(as.character(length(lines)), lines), connection)
  costs <- as.numeric(readLines(connection, n = length(lines)))
  # irace's own check of each answer, as for a target runner's
  lapply(seq_along(experiments), function(i) {
    exec.target.runner(experiments[[i]], scenario, function(experiment, scenario) {
      list(cost = costs[i])
    })
  })
}

parameters <- readParameters(file = parameter_file, digits = 2)
scenario <- checkScenario(list(targetRunnerParallel = run_experiments,
                               maxExperiments = budget, instances = "instance", seed = seed,
                               digits = 2, logFile = "", execDir = exec_dir, parallel = 1,
                               debugLevel = 0))
elites <- irace(scenario = scenario, parameters = parameters)
best <- removeConfigurationsMetaData(elites[1, , drop = FALSE])
writeLines(c("BEST", command_line(best[, parameters$names], parameters$switches[parameters$names])),
           connection)
close(connection)
