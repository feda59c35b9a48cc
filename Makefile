# The two commands of the README: `make run` and `make test`. Both create .venv if missing and
# install arcloc with its dependencies into it (re-installed only when pyproject.toml changes).
PYTHON ?= python3
VENV := .venv
STAMP := $(VENV)/.installed

.PHONY: run test regress bench clean

$(STAMP): pyproject.toml
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/arcloc run

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/python -m pytest -q --junitxml results/regress/pytest-junit.xml
	MPLBACKEND=Agg $(VENV)/bin/arcloc regress --junit results/regress/junit.xml
	MPLBACKEND=Agg $(VENV)/bin/arcloc regress --route unknown --junit results/regress/junit_route_unknown.xml

regress: $(STAMP)
	MPLBACKEND=Agg $(VENV)/bin/arcloc regress --junit results/regress/junit.xml
	MPLBACKEND=Agg $(VENV)/bin/arcloc regress --route unknown --junit results/regress/junit_route_unknown.xml

bench: $(STAMP)
	$(VENV)/bin/arcloc bench

clean:
	rm -rf $(VENV) .cache results/runs results/sweeps results/regress
