; Irrigation (derived predicates): water reaches a field through open valves from a
; spring, recursively; a valve may only be serviced while its downstream end is dry.
(define (domain irrigation)
  (:requirements :strips :typing :derived-predicates :negative-preconditions)
  (:types node)
  (:predicates (spring ?n - node) (pipe ?a ?b - node) (open ?a ?b - node)
               (wet ?n - node) (serviced ?a ?b - node) (worn ?a ?b - node))
  (:derived (wet ?n - node) (spring ?n))
  (:derived (wet ?n - node) (exists (?m - node) (and (wet ?m) (open ?m ?n))))
  (:action open-valve
    :parameters (?a ?b - node)
    :precondition (and (pipe ?a ?b) (not (open ?a ?b)) (not (worn ?a ?b)))
    :effect (open ?a ?b))
  (:action close-valve
    :parameters (?a ?b - node)
    :precondition (open ?a ?b)
    :effect (not (open ?a ?b)))
  (:action service
    :parameters (?a ?b - node)
    :precondition (and (pipe ?a ?b) (worn ?a ?b) (not (wet ?b)))
    :effect (and (not (worn ?a ?b)) (serviced ?a ?b))))
