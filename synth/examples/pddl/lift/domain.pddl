; A robot goes up from the lobby to the lab, two floors up.  The lift's door
; may jam (try again); the stairs always work, one floor at a time.
(define (domain lift)
  (:requirements :typing :negative-preconditions :non-deterministic)
  (:types floor)
  (:predicates (at ?f - floor) (above ?a - floor ?b - floor) (next ?a - floor ?b - floor))
  (:action lift
    :parameters (?a - floor ?b - floor)
    :precondition (and (at ?a) (above ?b ?a))
    :effect (oneof (and (not (at ?a)) (at ?b)) (and)))
  (:action stairs
    :parameters (?a - floor ?b - floor)
    :precondition (and (at ?a) (next ?a ?b))
    :effect (and (not (at ?a)) (at ?b))))
