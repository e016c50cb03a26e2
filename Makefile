# Two commands on a fresh machine with Python 3.11+:
#   make report   set up .venv and run the paper's study: reports/top6.csv, study.csv,
#                 figures and reports/report.html
#   make test     set up .venv and run the test suite
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: report test bench setup

setup: $(VENV)/.installed

# One line per step; pip's own output goes to .venv/install.log and is shown only if it fails.
$(VENV)/.installed: pyproject.toml
	@echo "setting up $(VENV) (about a minute the first time)"
	@$(PYTHON) -m venv $(VENV)
	@$(BIN)/python -m pip install --upgrade pip > $(VENV)/install.log 2>&1 || (cat $(VENV)/install.log; exit 1)
	@$(BIN)/python -m pip install -e '.[test,sim]' >> $(VENV)/install.log 2>&1 || (cat $(VENV)/install.log; exit 1)
	@echo "installed psr and its dependencies (log: $(VENV)/install.log)"
	@touch $@

# The answer comes last: the workflow's own summary (its onsuccess) waits, the report is
# built, then psr.summary prints the summary, saying whether the report postdates every
# output. The workflow profile (profiles/default -> workflow/profiles/default) applies by
# itself and keeps Snakemake's output to the jobs' progress.
report: $(VENV)/.installed
	@PSR_SUMMARY_AFTER_REPORT=1 $(BIN)/snakemake
	@mkdir -p logs
	@echo "building reports/report.html (log: logs/report.log)"
	@$(BIN)/snakemake --report reports/report.html > logs/report.log 2>&1 || (cat logs/report.log; exit 1)
	@$(BIN)/python -m psr.summary

test: $(VENV)/.installed
	$(BIN)/python -m pytest -q

bench: $(VENV)/.installed
	$(BIN)/python benchmarks/bench_forward.py
	$(BIN)/python benchmarks/bench_workspace.py
	$(BIN)/python benchmarks/bench_study.py
