; Courier (action costs): drive along roads of given lengths; total cost is distance.
(define (domain courier)
  (:requirements :strips :typing :action-costs)
  (:types place package)
  (:predicates (van-at ?p - place) (at ?k - package ?p - place) (loaded ?k - package) (road ?a ?b - place))
  (:functions (length ?a ?b - place) - number (total-cost) - number)
  (:action drive
    :parameters (?a ?b - place)
    :precondition (and (van-at ?a) (road ?a ?b))
    :effect (and (van-at ?b) (not (van-at ?a)) (increase (total-cost) (length ?a ?b))))
  (:action load
    :parameters (?k - package ?p - place)
    :precondition (and (van-at ?p) (at ?k ?p))
    :effect (and (loaded ?k) (not (at ?k ?p)) (increase (total-cost) 1)))
  (:action unload
    :parameters (?k - package ?p - place)
    :precondition (and (van-at ?p) (loaded ?k))
    :effect (and (at ?k ?p) (not (loaded ?k)) (increase (total-cost) 1))))
