; The lab is on the second floor; the office on the first.
(define (problem to-lab) (:domain lift)
  (:objects lobby office lab - floor)
  (:init (at lobby) (next lobby office) (next office lab)
         (above office lobby) (above lab lobby) (above lab office))
  (:goal (at lab)))
