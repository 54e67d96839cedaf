; A robot in a home.  Rooms are joined by open passages and by doors; a
; door may turn out to be locked when the robot tries it (oneof), and a
; locked door stays locked.
(define (domain home)
  (:requirements :typing :negative-preconditions :non-deterministic)
  (:types room door)
  (:predicates
    (at ?r - room)
    (passage ?a ?b - room)
    (door ?d - door ?a ?b - room)
    (tried ?d - door)
    (locked ?d - door))

  (:action move
    :parameters (?a ?b - room)
    :precondition (and (at ?a) (passage ?a ?b))
    :effect (and (not (at ?a)) (at ?b)))

  ; The first try of a door: either it opens and the robot goes through,
  ; or it is locked.
  (:action try-door
    :parameters (?d - door ?a ?b - room)
    :precondition (and (at ?a) (door ?d ?a ?b) (not (tried ?d)))
    :effect (and (tried ?d)
                 (oneof (and (not (at ?a)) (at ?b))
                        (locked ?d))))

  ; A door that opened once can be used again.
  (:action use-door
    :parameters (?d - door ?a ?b - room)
    :precondition (and (at ?a) (door ?d ?a ?b) (tried ?d) (not (locked ?d)))
    :effect (and (not (at ?a)) (at ?b))))
