# The software of every rule, for `snakemake --use-conda` (psr itself from this
# repository). Without --use-conda the rules run in the environment psr is installed in
# (`make report` builds it in .venv).
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - c-compiler
  - casadi>=3.6
  - numpy>=1.26
  - scipy>=1.11
  - shapely>=2.0
  - pandas>=2.1
  - matplotlib>=3.8
  - pyyaml>=6.0
  - jsonschema>=4.18
  - plotly>=5.18
  - pip
  - pip:
      - -e ../..
