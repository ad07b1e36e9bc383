"""The launcher behind tools/flotilla: subcommands reproduce, run, timing and faults.

tools/flotilla puts tools/ on sys.path and calls launcher.cli.main(). Modules (tools/README.md):
cli (the parser and the subcommand table), common (exit codes, messages, JSON), paths (binaries,
helper scripts), constants (fleet numbering from fleet_constants.json), options (argument types),
child (one binary in the foreground), results (metrics, checks, tables), scenario
(flotilla-scenario-info, lockstep refusals), fleet (the fleet's processes), shm (shared-memory
clean-up), gateway_status (the gateway's --status-out reader: mission time), process_faults,
netns (network-namespace glue), and one module per subcommand: reproduce, run, timing, faults.
"""
