; The same home without the kitchen: if the guest is in the study the robot
; cannot reach the yard, so no plan reaches the goal.
(define (problem cross-no-kitchen)
  (:domain sensing)
  (:objects living study yard - room)
  (:init (at living) (private study)
         (link living study) (link study yard))
  (:goal (at yard)))
