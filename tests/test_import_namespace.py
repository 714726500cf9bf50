"""The public import paths users need, pinned (mesa's tests/test_import_namespace.py is the
model): each face of the package exposes these names, and each is the owner's object."""

import importlib

import pytest

FACES = {
    "lctgames": ["MatrixGame", "load_game", "save_game", "__version__"],
    "lctgames.errors": ["LctInputError", "EventDataError", "GameFileError", "TreeTooLargeError"],
    "lctgames.games": ["MatrixGame", "game_from_dict", "load_game", "save_game"],
    "lctgames.equilibria": [
        "Agreement", "Equilibrium", "EquilibriumSet", "SocialOptimum", "compare_games",
        "dominated_strategies", "is_ess", "iterated_dominance", "nash_equilibria",
        "pure_equilibrium_cells", "regret", "social_optimum", "symmetric_stability",
        "tangent_definiteness", "unmatched",
    ],
    "lctgames.events": [
        "EVENT_SUFFIXES", "EventLog", "Intervals", "OPTIONAL_COLUMNS", "REQUIRED_COLUMNS",
        "contradictions", "intervals", "read_events", "reciprocal_pairs", "with_horizon",
        "write_events",
    ],
    "lctgames.extensive": [
        "CycleModel", "DEFAULT_MAX_NODES", "Gain", "GameTree", "LctTree", "ReductionReport",
        "TreeSummary", "assumption1_game", "best_response", "build_tree", "expected_payoffs",
        "induced_matrix", "load_model", "model_from_cells", "model_from_dict",
        "model_from_events", "path_payoffs", "reconcile_cycles", "reduction_check",
        "stationary_behaviour", "stationary_payoffs", "tree_regret",
    ],
    "lctgames.team": [
        "Baseline", "BoundRewardRule", "PRICE_CONVENTION", "Price", "REWARD_KINDS",
        "RewardRule", "SymmetricOptimum", "TEAM_SCOPES", "TeamAnalysis", "TeamOptimum",
        "aligned_game", "best_symmetric_mix", "price_ratio", "team_analysis", "team_game",
        "team_matrix", "team_optimum", "team_value",
    ],
    "lctgames.sweep": [
        "BUILTIN_TASKS", "MANIFEST_SUFFIX", "Param", "Run", "SweepAborted", "SweepConfig",
        "SweepResult", "Task", "canonical_json", "estimate_sweep", "expand_runs", "fingerprint",
        "flag", "get_task", "list_of", "load_config", "manifest_path", "one_of", "parse_config",
        "predicate", "read_records", "record_key", "records_table", "register_task",
        "run_grid", "run_key", "run_seed", "run_sweep", "scan_records", "table",
        "task_listing", "task_names", "tasks", "text",
    ],
    "lctgames.sim.foraging": [
        "FUEL_MODELS", "ForagingConfig", "ForagingResult", "MAX_AGENTS", "PRESETS",
        "SIMULATOR", "THESIS_FUEL_LIMIT", "choice_space", "method_key", "simulate",
        "train_acim",
    ],
    "lctgames.sim.maze": [
        "DEFAULT_METHODS", "MAPS", "MAX_AGENTS", "METHOD_KINDS", "Maze", "MazeConfig",
        "MazeMethod", "MazeResult", "SIMULATOR", "STATE_LABELS", "choice_space", "load_maze",
        "parse_maze", "parse_maze_method", "parse_maze_methods", "simulate_maze",
    ],
    "lctgames.sim.patrol": [
        "DEFAULT_METHODS", "FIGURE_STATES", "MAPS", "PatrolConfig", "PatrolResult",
        "SIMULATOR", "STATE_LABELS", "choice_space", "run_patrol", "simulate_patrol",
    ],
    "lctgames.sim.multiforage": [
        "BEHAVIOURS", "DEFAULT_THRESHOLD", "EVALUATE", "Environment", "FEATURES",
        "MultiForageConfig", "MultiForageResult", "N_STATES", "RewardSpec", "TEAM_SIZE",
        "TRAIN", "TRIALS", "hand_coded_policy", "make_environments", "parse_reward",
        "perceive", "policy_q", "run_teams", "simulate", "state_bits",
    ],
    "lctgames.sim.paths": [
        "CongestionEquilibria", "PathConfig", "PathResult", "SIMULATOR", "choice_space",
        "congestion_equilibria", "method_key", "simulate_paths", "split_text", "travel_times",
    ],
    "lctgames.figures": ["FAMILIES", "figure_captions", "make_all", "make_family"],
}  # fmt: skip

#: Names that left a face in the redesign, and where they live now.
MOVED = {
    ("lctgames.team", "team_outcome"): "lctgames.learning.team_outcome",
    ("lctgames.sim.foraging", "group_sweep"): "lctgames.experiments.foraging",
    ("lctgames.sim.foraging", "aibo_experiment"): "lctgames.experiments.foraging",
    ("lctgames.sim.foraging", "aibo_preliminary_q"): "lctgames.experiments.foraging",
    ("lctgames.sim.foraging", "default_demo_events"): "lctgames.experiments.foraging",
    ("lctgames.sim.maze", "goals_sweep"): "lctgames.experiments.maze",
}


@pytest.mark.parametrize("face", sorted(FACES))
def test_face_exposes_its_public_names(face):
    module = importlib.import_module(face)
    missing = [n for n in FACES[face] if not hasattr(module, n)]
    assert missing == [], f"{face} lacks {missing}"
    listed = getattr(module, "__all__", None)
    if listed is not None:
        assert set(FACES[face]) <= set(listed), set(FACES[face]) - set(listed)


@pytest.mark.parametrize("face, name", sorted(MOVED))
def test_moved_names_live_in_their_stage(face, name):
    assert not hasattr(importlib.import_module(face), name)
    assert hasattr(importlib.import_module(MOVED[face, name]), name)


def test_faces_re_export_the_owners_objects():
    import lctgames
    import lctgames.equilibria
    import lctgames.sim.foraging
    from lctgames.equilibria.nash import nash_equilibria
    from lctgames.games.matrix import MatrixGame
    from lctgames.sim.foraging.engine import simulate

    assert lctgames.MatrixGame is MatrixGame
    assert lctgames.equilibria.nash_equilibria is nash_equilibria
    assert lctgames.sim.foraging.simulate is simulate
