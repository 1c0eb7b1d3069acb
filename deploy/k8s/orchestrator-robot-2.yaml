# The second robot's orchestrator: orchestrator-robot-1.yaml for robot-2 (its address, its secret
# losae-robot-2), on the same PostgreSQL memory; losae-fleet (fleet.yaml) splits searches between
# the two.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: losae-orchestrator-robot-2
  labels: {app.kubernetes.io/name: losae-orchestrator, app.kubernetes.io/part-of: losae, losae.farm/robot: robot-2}
spec:
  serviceName: losae-orchestrator-robot-2
  replicas: 1  # the robot has one lease holder: never more than one
  selector:
    matchLabels: {app.kubernetes.io/name: losae-orchestrator, losae.farm/robot: robot-2}
  template:
    metadata:
      labels: {app.kubernetes.io/name: losae-orchestrator, app.kubernetes.io/part-of: losae, losae.farm/robot: robot-2}
      annotations: {prometheus.io/scrape: "true", prometheus.io/port: "9101"}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 10001, fsGroup: 10001}
      terminationGracePeriodSeconds: 30
      containers:
        - name: orchestrator
          image: losae
          args: ["orchestrator"]
          ports:
            - {name: grpc, containerPort: 50051}
            - {name: metrics, containerPort: 9101}
          env:
            - {name: LOSAE_ROBOT_ADDR, value: "192.168.80.4:443"}
            - {name: LOSAE_ROBOT_TLS, value: "true"}
            - {name: LOSAE_ROBOT_CA, value: /etc/losae/robot/robot-ca.pem}
            - name: LOSAE_ROBOT_USERNAME
              valueFrom: {secretKeyRef: {name: losae-robot-2, key: username}}
            - {name: LOSAE_ROBOT_PASSWORD_FILE, value: /etc/losae/robot/password}
            - {name: LOSAE_REASONING_ADDR, value: "losae-reasoning:50053"}
            - {name: LOSAE_PLANNING_ADDR, value: "losae-planning:50054"}
            - {name: LOSAE_PERCEPTION_ADDR, value: "losae-perception:50052"}
            - {name: LOSAE_DB, value: /var/lib/losae/orchestrator.db}
            - {name: LOSAE_STORE, value: "postgresql://losae@losae-postgres:5432/losae"}
            - {name: LOSAE_STORE_PASSWORD_FILE, value: /etc/losae/postgres/password}
            - {name: LOSAE_AUTH_TOKENS_FILE, value: /etc/losae/tokens/tokens}
            - {name: LOSAE_TLS_CERT, value: /etc/losae/tls/tls.crt}
            - {name: LOSAE_TLS_KEY, value: /etc/losae/tls/tls.key}
            - {name: LOSAE_TLS_CA, value: /etc/losae/tls/ca.crt}
            - {name: LOSAE_SERVICE_TLS_CA, value: /etc/losae/tls/ca.crt}
            - {name: LOSAE_SERVICE_TLS_CERT, value: /etc/losae/tls/tls.crt}
            - {name: LOSAE_SERVICE_TLS_KEY, value: /etc/losae/tls/tls.key}
          resources:
            requests: {cpu: "250m", memory: 256Mi}
            limits: {memory: 1Gi}
          readinessProbe:
            exec: {command: ["/usr/local/bin/losae-entrypoint", "health"]}
            periodSeconds: 10
          livenessProbe:
            exec: {command: ["/usr/local/bin/losae-entrypoint", "health"]}
            initialDelaySeconds: 20
            periodSeconds: 20
          securityContext: {allowPrivilegeEscalation: false}
          volumeMounts:
            - {name: data, mountPath: /var/lib/losae}
            - {name: tls, mountPath: /etc/losae/tls, readOnly: true}
            - {name: robot, mountPath: /etc/losae/robot, readOnly: true}
            - {name: tokens, mountPath: /etc/losae/tokens, readOnly: true}
            - {name: postgres, mountPath: /etc/losae/postgres, readOnly: true}
      volumes:
        - name: tls
          secret: {secretName: losae-tls}
        - name: robot
          secret: {secretName: losae-robot-2}
        - name: tokens
          secret: {secretName: losae-api-tokens}
        - name: postgres
          secret: {secretName: losae-postgres}
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests: {storage: 1Gi}
---
apiVersion: v1
kind: Service
metadata:
  name: losae-orchestrator-robot-2
  labels: {app.kubernetes.io/name: losae-orchestrator, app.kubernetes.io/part-of: losae, losae.farm/robot: robot-2}
spec:
  selector: {app.kubernetes.io/name: losae-orchestrator, losae.farm/robot: robot-2}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc}
    - {name: metrics, port: 9101, targetPort: metrics}
