; Switchboard (ADL): flipping a switch toggles every lamp wired to it (conditional effects
; under forall); a room is finished when every lamp in it is lit (forall + imply in the
; goal); the electrician may only flip a switch in a room with some lit lamp or a torch
; (exists, or).
(define (domain switchboard)
  (:requirements :adl :typing)
  (:types switch lamp room)
  (:predicates (wired ?s - switch ?l - lamp) (lit ?l - lamp) (in ?x - (either switch lamp) ?r - room)
               (at ?r - room) (torch) (adjacent ?a ?b - room))
  (:action walk
    :parameters (?from ?to - room)
    :precondition (and (at ?from) (or (adjacent ?from ?to) (adjacent ?to ?from)))
    :effect (and (at ?to) (not (at ?from))))
  (:action flip
    :parameters (?s - switch ?r - room)
    :precondition (and (at ?r) (in ?s ?r)
                       (or (torch) (exists (?l - lamp) (and (in ?l ?r) (lit ?l)))))
    :effect (forall (?l - lamp)
              (when (wired ?s ?l)
                (and (when (lit ?l) (not (lit ?l)))
                     (when (not (lit ?l)) (lit ?l)))))))
