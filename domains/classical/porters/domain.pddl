; Porters: a two-handed robot carries parcels between rooms (gripper-like, STRIPS + typing).
(define (domain porters)
  (:requirements :strips :typing)
  (:types room parcel hand)
  (:predicates (robot-at ?r - room)
               (at ?p - parcel ?r - room)
               (free ?h - hand)
               (carry ?p - parcel ?h - hand))
  (:action move
    :parameters (?from ?to - room)
    :precondition (robot-at ?from)
    :effect (and (robot-at ?to) (not (robot-at ?from))))
  (:action pick
    :parameters (?p - parcel ?r - room ?h - hand)
    :precondition (and (at ?p ?r) (robot-at ?r) (free ?h))
    :effect (and (carry ?p ?h) (not (at ?p ?r)) (not (free ?h))))
  (:action drop
    :parameters (?p - parcel ?r - room ?h - hand)
    :precondition (and (carry ?p ?h) (robot-at ?r))
    :effect (and (at ?p ?r) (free ?h) (not (carry ?p ?h)))))
