from __future__ import annotations

import pytest

from maple_controller.modules.catalogue import (
    AUTOMODE,
    AUTOMODE_BT_2018,
    Behaviour,
    BEHAVIOUR_ENTRIES,
    CatalogueError,
    Condition,
    CONDITION_ENTRIES,
    DEFAULT_PROFILE_NAME,
    module_spec,
    Parameter,
    ParameterType,
    profile_by_name,
    PROFILES,
)


def test_module_codes_are_automodes():
    assert [int(b) for b in Behaviour] == list(range(6))
    assert Behaviour.ATTRACTION == 4 and Behaviour.REPULSION == 5
    assert [int(c) for c in Condition] == list(range(6))
    assert Condition.NEIGHBOUR_COUNT == 3 and Condition.FIXED_PROBABILITY == 5


@pytest.mark.parametrize('module', [*Behaviour, *Condition])
def test_every_module_has_exactly_one_spec_under_its_code(module):
    spec = module_spec(module)
    assert spec.module is module and spec.code == int(module)
    assert spec.name == module.name.lower()


def test_registry_is_complete_and_in_code_order():
    assert tuple(spec.module for spec in BEHAVIOUR_ENTRIES) == tuple(Behaviour)
    assert tuple(spec.module for spec in CONDITION_ENTRIES) == tuple(Condition)


# (module, [(AutoMoDe name, type, low, high, truncated)]), SPEC section 3 and facts a.1 / b.
EXPECTED_PARAMETERS = [
    (Behaviour.EXPLORATION, [('rwm', ParameterType.INTEGER, 1, 100, False)]),
    (Behaviour.STOP, []),
    (Behaviour.PHOTOTAXIS, []),
    (Behaviour.ANTI_PHOTOTAXIS, []),
    (Behaviour.ATTRACTION, [('att', ParameterType.REAL, 1, 5, True)]),
    (Behaviour.REPULSION, [('rep', ParameterType.REAL, 1, 5, True)]),
    (Condition.BLACK_FLOOR, [('p', ParameterType.REAL, 0, 1, False)]),
    (Condition.GRAY_FLOOR, [('p', ParameterType.REAL, 0, 1, False)]),
    (Condition.WHITE_FLOOR, [('p', ParameterType.REAL, 0, 1, False)]),
    (Condition.NEIGHBOUR_COUNT,
     [('p', ParameterType.INTEGER, 0, 10, True), ('w', ParameterType.REAL, 0, 20, False)]),
    (Condition.INVERTED_NEIGHBOUR_COUNT,
     [('p', ParameterType.INTEGER, 0, 10, True), ('w', ParameterType.REAL, 0, 20, False)]),
    (Condition.FIXED_PROBABILITY, [('p', ParameterType.REAL, 0, 1, False)]),
]


@pytest.mark.parametrize(('module', 'expected'), EXPECTED_PARAMETERS)
def test_parameters_have_the_reference_names_types_and_domains(module, expected):
    actual = [(p.name, p.kind, p.low, p.high, p.truncated_to_integer)
              for p in module_spec(module).parameters]
    assert actual == expected


def test_parameter_lookup_names_the_allowed_parameters():
    assert module_spec(Behaviour.EXPLORATION).parameter('rwm').symbol == 'tau'
    with pytest.raises(CatalogueError, match=r"exploration has no parameter 'att' .*rwm"):
        module_spec(Behaviour.EXPLORATION).parameter('att')
    with pytest.raises(CatalogueError, match='none'):
        module_spec(Behaviour.STOP).parameter('p')


def test_parameter_domain_checks_bounds_and_integrality():
    rwm = module_spec(Behaviour.EXPLORATION).parameter('rwm')
    assert rwm.contains(1) and rwm.contains(100) and not rwm.contains(0)
    assert not rwm.contains(2.5) and not rwm.contains(float('nan'))
    assert module_spec(Behaviour.ATTRACTION).parameter('att').contains(3.25)
    with pytest.raises(CatalogueError, match='empty domain'):
        Parameter('x', 'x', ParameterType.REAL, 2.0, 1.0)
    with pytest.raises(CatalogueError, match='non-integral'):
        Parameter('x', 'x', ParameterType.INTEGER, 0.0, 1.5)




def test_profiles_carry_spec_section_3_differences():
    assert (AUTOMODE.obstacle_threshold, AUTOMODE.cos_floor) == (0.1, None)
    assert AUTOMODE.repulsion_scales_with_alpha and not AUTOMODE.unsigned_neighbour_arithmetic
    assert (AUTOMODE_BT_2018.obstacle_threshold, AUTOMODE_BT_2018.cos_floor) == (0.5, -0.5)
    assert not AUTOMODE_BT_2018.repulsion_scales_with_alpha
    assert AUTOMODE_BT_2018.unsigned_neighbour_arithmetic
    assert (AUTOMODE.black_floor_threshold, AUTOMODE_BT_2018.black_floor_threshold) == (0.1, 0.01)


def test_profiles_are_found_by_name_and_the_default_is_automode():
    assert profile_by_name('automode') is AUTOMODE
    assert profile_by_name('automode-bt-2018') is AUTOMODE_BT_2018
    assert profile_by_name(DEFAULT_PROFILE_NAME) is AUTOMODE
    assert len({p.name for p in PROFILES}) == len(PROFILES)


def test_unknown_profile_error_names_it_and_the_known_profiles():
    with pytest.raises(
            CatalogueError,
            match=r"unknown module profile 'automode-2018' \(known: automode, automode-bt-2018\)"):
        profile_by_name('automode-2018')


def test_profiles_and_specs_are_frozen():
    with pytest.raises(AttributeError):
        AUTOMODE.obstacle_threshold = 0.3  # type: ignore[misc]
