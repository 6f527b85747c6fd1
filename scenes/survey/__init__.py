"""The systematic survey of the paper (section III.A): 6 starts × 28 targets × 27 obstacles = 4536 movements.

Three rooms (docs/SURVEY.md gives the design):

- :mod:`scenes.survey.design`: the cases and their ids (``"s{s}-t{t}-o{o}"``, index
  (28 s + t) · 27 + o), the obstacle grid, the start postures (data: ``scenes/data/survey_starts.yaml``,
  found by :mod:`scenes.survey.starts`, ``python -m scenes.survey --regenerate-starts``), a case's scene;
- :mod:`scenes.survey.run`: one case, a chunk of cases, every case on any ``concurrent.futures.Executor``;
- :mod:`scenes.survey.report`: the summary (survey.json), the headline, the figure (survey.png), and
  the compact results record README.md quotes (docs/results/survey.json).

>>> from scenes import survey
>>> rec = survey.case_record("s2-t17-o13")           # lightweight: ids, positions
>>> scene = survey.case("s2-t17-o13")                # a scenes.Scene (defaults, 60 s, dt 0.025)
>>> results = survey.run_survey(survey.select(sample=50, seed=1))   # doctest: +SKIP
>>> summary = survey.summarize(results); survey.write_report("out", summary)   # doctest: +SKIP
>>> survey.case("s2-t17-o13", robot="panda")      # the same case in the Panda's scaled design  # doctest: +SKIP
"""

from scenes.survey.design import (
    CORA_REACH_M,
    CORA_SHOULDER_M,
    DEFAULT_ROBOT,
    DT_S,
    DURATION_S,
    FORWARD_DISTANCE_M,
    GRID,
    N_CASES,
    N_OBSTACLES,
    N_STARTS,
    N_TARGETS,
    OBSTACLE_LENGTH_M,
    OBSTACLE_RADIUS_M,
    PAPER,
    START_NAMES,
    START_Y_M,
    START_Z_M,
    STARTS_PATH,
    TARGET_AXIS,
    TARGET_X_M,
    TARGET_Y_M,
    TARGET_Z_M,
    TARGETS,
    Design,
    SurveyCase,
    case,
    case_id,
    case_record,
    cases,
    grid_frame,
    obstacle,
    obstacle_centres,
    parse_id,
    scaled_point,
    select,
    start_configurations,
    start_position,
    starts_data,
    starts_path,
    survey_design,
)
from scenes.survey.report import (
    ROBOT_TITLES,
    failure_lines,
    headline,
    outcome_counts,
    percent,
    read_results,
    results_record,
    summarize,
    write_figure,
    write_report,
    write_results,
)
from scenes.survey.run import CHUNK_SIZE, ERROR, run_survey, simulate_case, simulate_chunk

__all__ = ["CHUNK_SIZE", "CORA_REACH_M", "CORA_SHOULDER_M", "DEFAULT_ROBOT", "DT_S", "Design", "ROBOT_TITLES",
           "scaled_point", "survey_design", "starts_path", "DURATION_S", "ERROR", "FORWARD_DISTANCE_M", "GRID", "N_CASES", "N_OBSTACLES",
           "N_STARTS", "N_TARGETS", "OBSTACLE_LENGTH_M", "OBSTACLE_RADIUS_M", "PAPER", "STARTS_PATH", "START_NAMES",
           "START_Y_M", "START_Z_M", "TARGETS", "TARGET_AXIS", "TARGET_X_M", "TARGET_Y_M", "TARGET_Z_M", "SurveyCase",
           "case", "case_id", "case_record", "cases", "failure_lines", "grid_frame", "headline", "obstacle",
           "obstacle_centres", "outcome_counts", "parse_id", "percent", "read_results", "results_record", "run_survey", "select",
           "simulate_case", "simulate_chunk", "start_configurations", "start_position", "starts_data", "summarize",
           "write_figure", "write_report", "write_results"]
