; From the living room to the yard: through the study if it is empty,
; else through the kitchen.
(define (problem cross)
  (:domain sensing)
  (:objects living study kitchen yard - room)
  (:init (at living) (private study)
         (link living study) (link study yard)
         (link living kitchen) (link kitchen yard))
  (:goal (at yard)))
