"""What the observer infers, and whether a divulged plan is acceptable
(docs/MODEL.md §3, §4).

Modules
-------
observers  observer states, estimates and ``check`` (§3)
verify     every condition on a divulged plan, checked by the §2–§3 algorithms (§4)
"""
