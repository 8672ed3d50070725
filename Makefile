# Everything sets itself up: `make demo` and `make test` create .venv and install into it.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test lint docs install validation clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	$(BIN)/wheelrail compile
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	mkdir -p demo
	$(BIN)/wheelrail profiles list
	$(BIN)/wheelrail profiles show S1002
	$(BIN)/wheelrail profiles show 60E1:inclination=1/40
	$(BIN)/wheelrail profiles check profiles_db/data/contact/*.whl profiles_db/data/contact/worn_high_mileage.prw
	$(BIN)/wheelrail profiles plot S1002 60E1:inclination=1/40 measured-wheel-car7216 -o demo/profiles.png
	$(BIN)/wheelrail build --wheel S1002 --rail 60E1 --inclination 1/40 -o demo/s1002_60e1.nc
	$(BIN)/wheelrail inspect demo/s1002_60e1.nc
	$(BIN)/wheelrail build --wheel measured-wheel-car7216 --rail 60E1 --inclination 1/40 --smooth 2 -o demo/car7216_60e1.nc
	$(BIN)/wheelrail inspect demo/car7216_60e1.nc --plot demo/car7216_60e1.png
	WHEELRAIL_CACHE=demo/tables $(BIN)/wheelrail simulate examples/bogie_curve.toml -o demo/bogie_curve.nc --plot demo/bogie_curve.png
	WHEELRAIL_CACHE=demo/tables $(BIN)/wheelrail quasi-static examples/bogie_curve.toml --yaw 10 -o demo/quasi_static.nc --plot demo/quasi_static.png
	WHEELRAIL_CACHE=demo/tables $(BIN)/wheelrail creep-curves examples/bogie_curve.toml --plot demo/creep_curves.png
	WHEELRAIL_CACHE=demo/tables $(BIN)/wheelrail critical-speed examples/critical_speed.toml -o demo/critical_speed.nc --plot demo/critical_speed.png
	$(BIN)/wheelrail build --wheel S1002 --rail 60E1 --inclination 1/40 --single-wheel --psi -80:80:10 --phi -20:20:5 -o demo/s1002_60e1_single_wheel.nc
	$(BIN)/wheelrail inspect demo/s1002_60e1_single_wheel.nc
	$(BIN)/wheelrail batch examples/fleet_pairs.csv -o demo/fleet --workers 2 --psi 0:0:1 --smooth 2 --no-progress
	$(BIN)/wheelrail fleet-summary demo/fleet --plot demo/fleet_conicity.png --limit 0.3
	WHEELRAIL_CACHE=demo/tables $(BIN)/wheelrail compare-bogies examples/tram_comparison.toml -o demo/tram_comparison --sweep steering_gain=-0.5,0

# Runs the checks and benchmarks and writes docs/validation.md (about 7 minutes on 2 cores).
validation: $(STAMP)
	$(BIN)/python tools/validation_report.py

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m pytest -n auto --dist loadfile

# The site, with the notebooks run (numba's cache from the install stamp keeps that quick).
docs: $(STAMP)
	$(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html
	@echo "The site is in docs/_build/html (open docs/_build/html/index.html)."

clean:
	rm -rf $(VENV) demo .pytest_cache .hypothesis docs/_build docs/generated
